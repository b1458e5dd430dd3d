#!/usr/bin/env bash
# A short animation from a run's pictures (`fluidsim run --render` writes frame_NNNNN.png, one
# per output):
#   bash scripts/animate.sh RUN_DIR [ANIMATION] [--fps N] [--width PIXELS]
# ANIMATION ends in .mp4 (H.264, yuv420p, plays in browsers) or .gif (one palette for the clip);
# default RUN_DIR/animation.mp4. --fps: frames a second (default 20, real time for outputs
# every 0.05 s); --width: scaled to this width, the height kept in proportion (default: the
# frames'). Needs ffmpeg (scripts/install_deps.sh installs it).
set -euo pipefail
usage() { echo "usage: bash scripts/animate.sh RUN_DIR [ANIMATION.mp4|.gif] [--fps N] [--width PIXELS]" >&2; exit 2; }
[ $# -ge 1 ] || usage
dir=$1
shift
out="$dir/animation.mp4"
if [ $# -ge 1 ] && [[ $1 != --* ]]; then out=$1; shift; fi
fps=20
width=""
while [ $# -gt 0 ]; do
  case $1 in
    --fps) [ $# -ge 2 ] || usage; fps=$2; shift 2 ;;
    --width) [ $# -ge 2 ] || usage; width=$2; shift 2 ;;
    *) usage ;;
  esac
done
[[ $fps =~ ^[0-9]+(\.[0-9]+)?$ ]] && awk -v f="$fps" 'BEGIN { exit !(f > 0 && f <= 120) }' ||
  { echo "animate.sh: --fps $fps: a number of frames a second in (0, 120] is allowed" >&2; exit 2; }
[ -z "$width" ] || { [[ $width =~ ^[0-9]+$ ]] && [ "$width" -ge 16 ] && [ "$width" -le 7680 ]; } ||
  { echo "animate.sh: --width $width: a whole number of pixels in [16, 7680] is allowed" >&2; exit 2; }
command -v ffmpeg >/dev/null ||
  { echo "animate.sh: ffmpeg is not installed (bash scripts/install_deps.sh installs it)" >&2; exit 3; }
[ -d "$dir" ] || { echo "animate.sh: $dir is not a folder" >&2; exit 2; }
first=$(find "$dir" -maxdepth 1 -name 'frame_[0-9][0-9][0-9][0-9][0-9].png' | sort | head -1)
[ -n "$first" ] || { echo "animate.sh: $dir has no frame_NNNNN.png (make them with fluidsim run --render)" >&2; exit 2; }
start=$(basename "$first" .png)
start=$((10#${start#frame_}))
scale=""
[ -z "$width" ] || scale="scale=$width:-2:flags=lanczos,"
case $out in
  *.mp4)
    ffmpeg -nostdin -y -loglevel error -framerate "$fps" -start_number "$start" -i "$dir/frame_%05d.png" \
      -vf "${scale}format=yuv420p" -c:v libx264 -crf 23 -movflags +faststart "$out.tmp.mp4" ;;
  *.gif)
    ffmpeg -nostdin -y -loglevel error -framerate "$fps" -start_number "$start" -i "$dir/frame_%05d.png" \
      -vf "${scale}split[a][b];[a]palettegen=stats_mode=diff[p];[b][p]paletteuse=dither=bayer:bayer_scale=3" \
      -loop 0 "$out.tmp.gif" ;;
  *) echo "animate.sh: $out: an animation's name ends in .mp4 or .gif" >&2; exit 2 ;;
esac
mv -f "$out.tmp.${out##*.}" "$out"
frames=$(find "$dir" -maxdepth 1 -name 'frame_[0-9][0-9][0-9][0-9][0-9].png' | wc -l)
echo "wrote $out: $frames frames at $fps a second"
