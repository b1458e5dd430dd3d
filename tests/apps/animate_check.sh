#!/usr/bin/env bash
# scripts/animate.sh on a run's pictures: an MP4 and a GIF with one frame per picture, at the
# asked width, and clear refusals of a folder without pictures and of a bad option.
#   animate_check.sh SOURCE_DIR RUN_DIR WORK_DIR
set -euo pipefail
src=$1 run=$2 work=$3
rm -rf "$work"
mkdir -p "$work/empty"
animate="$src/scripts/animate.sh"
frames=$(find "$run" -maxdepth 1 -name 'frame_*.png' | wc -l)
[ "$frames" -ge 2 ] || { echo "FAIL: $run has $frames pictures, the test needs 2 or more"; exit 1; }
count() { ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$1"; }
size() { ffprobe -v error -select_streams v:0 -show_entries stream=width,height -of csv=p=0:s=x "$1"; }
for ext in mp4 gif; do
  bash "$animate" "$run" "$work/clip.$ext" --fps 10 --width 480
  n=$(count "$work/clip.$ext")
  [ "$n" = "$frames" ] || { echo "FAIL: clip.$ext has $n frames, the run $frames pictures"; exit 1; }
  s=$(size "$work/clip.$ext")
  [ "$s" = "480x270" ] || { echo "FAIL: clip.$ext is $s, not 480x270 (960x540 at width 480)"; exit 1; }
  [ ! -e "$work/clip.$ext.tmp.$ext" ] || { echo "FAIL: a temporary file was left"; exit 1; }
done
expect() {  # expect CODE PATTERN COMMAND...
  local code=$1 pattern=$2 rc=0
  shift 2
  out=$("$@" 2>&1) || rc=$?
  [ "$rc" = "$code" ] || { echo "FAIL: '$*' exited $rc, not $code: $out"; exit 1; }
  echo "$out" | grep -q -- "$pattern" || { echo "FAIL: '$*' said '$out', not /$pattern/"; exit 1; }
}
expect 2 "has no frame_NNNNN.png" bash "$animate" "$work/empty"
expect 2 "in (0, 120\] is allowed" bash "$animate" "$run" "$work/x.mp4" --fps 0
expect 2 "ends in .mp4 or .gif" bash "$animate" "$run" "$work/x.avi"
expect 2 "is not a folder" bash "$animate" "$work/missing"
echo "animate.sh: passed ($frames frames)"
