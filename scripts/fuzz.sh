#!/usr/bin/env bash
# The fuzz targets (docs/tests.md, "Fuzzing"): builds them in build-asan/ (clang, libFuzzer, ASan
# and UBSan; the core, the CPU reference and the simulation library; no Vulkan), writes the seed
# corpora (the bundled scenes, meshes and small PNGs, checkpoints of a small run) and a
# dictionary of the scene format's keys and words, runs each target, and prints per target the
# executions, the coverage (libFuzzer's edges and features), the corpus and the findings.
#   scripts/fuzz.sh [--time SECONDS | --runs N] [TARGET ...]   (targets: scene checkpoint png obj)
# Default: 30 s each, all four (.ci/run). Long runs: --runs 10000000, or --time 3600. The corpora
# grow in build-asan/fuzz/corpus/<target>/ from run to run. Exits 1 on a finding, naming its file
# (build-asan/fuzz/findings/<target>/): fix it, then add the file under tests/data/fuzz/<target>/,
# where the simulation tests replay it (tests/simulation/test_fuzz_replay.cpp).
set -euo pipefail
cd "$(dirname "$0")/.."
limit=(-max_total_time=30)
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --time) limit=(-max_total_time="$2"); shift 2 ;;
    --runs) limit=(-runs="$2"); shift 2 ;;
    scene|checkpoint|png|obj) targets+=("$1"); shift ;;
    *) echo "fuzz.sh: unknown argument '$1' (allowed: --time SECONDS, --runs N, scene, checkpoint, png, obj)" >&2; exit 2 ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || targets=(scene checkpoint png obj)

# The build scripts/sanitize.sh uses (scripts/asan_configure.sh), with the fuzz targets.
bash scripts/asan_configure.sh > build-asan.log 2>&1 || { cat build-asan.log >&2; exit 1; }
cmake --build build-asan --parallel "$(nproc)" --target fuzz_seeds "${targets[@]/#/fuzz_}" >> build-asan.log 2>&1 \
  || { tail -50 build-asan.log >&2; exit 1; }
rm -f build-asan.log

seeds=build-asan/fuzz/seeds
rm -rf "$seeds" && mkdir -p "$seeds"/{scene,checkpoint,png,obj}
build-asan/tests/fuzz/fuzz_seeds "$seeds"
cp scenes/*.json scenes/*/*.json tests/data/*.json "$seeds/scene/"
cp scenes/meshes/*.obj "$seeds/obj/"
python3 - "$seeds" <<'PY'
# Small PNGs of every colour type libpng reads (gray 8 and 16 bits, gray + alpha, palette, RGB,
# RGBA), and the scene format's keys and words (from the bundled scenes) as a dictionary.
import json, pathlib, struct, sys, zlib
seeds = pathlib.Path(sys.argv[1])
def png(name, w, h, colour, depth, row, palette=None):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    raw = b"".join(b"\0" + row(y) for y in range(h))
    body = chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, colour, 0, 0, 0))
    if palette: body += chunk(b"PLTE", palette)
    body += chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
    (seeds / "png" / name).write_bytes(b"\x89PNG\r\n\x1a\n" + body)
png("gray8.png", 8, 8, 0, 8, lambda y: bytes((x * 32 + y * 4) % 256 for x in range(8)))
png("gray16.png", 8, 4, 0, 16, lambda y: b"".join(struct.pack(">H", x * 8000 + y) for x in range(8)))
png("gray_alpha.png", 4, 4, 4, 8, lambda y: bytes(v for x in range(4) for v in (x * 60, 255)))
png("palette.png", 4, 4, 3, 8, lambda y: bytes((x + y) % 2 for x in range(4)), palette=b"\0\0\0\xff\xff\xff")
png("rgb.png", 4, 4, 2, 8, lambda y: bytes(v for x in range(4) for v in (x * 60, y * 60, 9)))
png("rgba.png", 4, 4, 6, 8, lambda y: bytes(v for x in range(4) for v in (x * 60, y * 60, 9, 200)))
words = set()
def walk(v):
    if isinstance(v, dict):
        for k, x in v.items(): words.add(k); walk(x)
    elif isinstance(v, list):
        for x in v: walk(x)
    elif isinstance(v, str) and len(v) < 16: words.add(v)
for f in (seeds / "scene").glob("*.json"):
    walk(json.loads(f.read_text()))
lines = ['"\\"%s\\""' % w.replace("\\", "\\\\").replace('"', '\\"') for w in sorted(words)]
lines += ['"1e308"', '"-0"', '"NaN"', '"[]"', '"{}"', '"null"', '"true"', '"false"']
(seeds.parent / "scene.dict").write_text("\n".join(lines) + "\n")
(seeds.parent / "png.dict").write_text("\n".join('"%s"' % c for c in
    ["IHDR", "PLTE", "IDAT", "IEND", "tRNS", "gAMA", "sBIT", "bKGD", "iCCP", "sRGB", "pHYs", "zTXt", "tEXt"]) + "\n")
(seeds.parent / "obj.dict").write_text("\n".join('"%s"' % c for c in
    ["v ", "vt ", "vn ", "f ", "g ", "o ", "s 1", "usemtl ", "mtllib ", "l ", "p ", "/", "//", "-1", "1e30", "nan"]) + "\n")
PY

declare -A max_len=([scene]=8192 [checkpoint]=65536 [png]=8192 [obj]=8192)
declare -A dict=([scene]=scene.dict [checkpoint]="" [png]=png.dict [obj]=obj.dict)
found=0
printf '%-11s %12s %10s %10s %9s %7s %8s  %s\n' target executions "execs/s" "cov edges" features corpus "rss MB" findings
for t in "${targets[@]}"; do
  rm -rf "build-asan/fuzz/findings/$t"  # this run's findings alone
  mkdir -p "build-asan/fuzz/corpus/$t" "build-asan/fuzz/findings/$t"
  args=("${limit[@]}" -max_len="${max_len[$t]}" -print_final_stats=1 -timeout=25 -rss_limit_mb=4096
        -artifact_prefix="build-asan/fuzz/findings/$t/")
  [ -n "${dict[$t]}" ] && args+=(-dict="build-asan/fuzz/${dict[$t]}")
  log="build-asan/fuzz/$t.log"
  rc=0
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "build-asan/tests/fuzz/fuzz_$t" "${args[@]}" "build-asan/fuzz/corpus/$t" "$seeds/$t" > "$log" 2>&1 || rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log" | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<< "$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<< "$last")
  corpus=$(find "build-asan/fuzz/corpus/$t" -type f | wc -l)
  # A crash, a leak, a timeout (over -timeout) or running out of memory is a finding; libFuzzer's
  # slow-unit files (an input over 10 s, e.g. a large picture decoded on a busy machine) are listed
  # and kept, not counted.
  findings=$(find "build-asan/fuzz/findings/$t" -type f ! -name 'slow-unit-*' | wc -l)
  slow=$(find "build-asan/fuzz/findings/$t" -type f -name 'slow-unit-*' | wc -l)
  [ "$slow" -eq 0 ] || echo "fuzz.sh: $t: $slow slow input(s) kept in build-asan/fuzz/findings/$t (not a finding)" >&2
  printf '%-11s %12s %10s %10s %9s %7s %8s  %s\n' "$t" "${execs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" "$corpus" \
    "${rss:-?}" "$findings"
  if [ "$rc" -ne 0 ] || [ "$findings" -gt 0 ]; then
    found=1
    echo "fuzz.sh: $t: a finding (exit $rc): $(find "build-asan/fuzz/findings/$t" -type f ! -name 'slow-unit-*' | head -5 | tr '\n' ' ')" >&2
    grep -E "ERROR|SUMMARY|runtime error|terminate|what\(\)" "$log" | head -8 >&2 || true
    echo "  (whole log: $log; replay: build-asan/tests/fuzz/fuzz_$t FILE)" >&2
  fi
done
exit "$found"
