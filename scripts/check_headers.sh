#!/usr/bin/env bash
# Include hygiene: every public header (core/, simulation/, backend_vulkan/, render_vulkan/
# include/fluid/*.h, the installed package's) compiles alone, with nothing included before it,
# against LLVM's libc++, whose headers bring in fewer of each other than libstdc++'s: a header that
# leans on another's includes (std::max without <algorithm>, which MSVC's <cmath> does not bring
# in either) stops here as it would on Windows. Needs the native build's generated headers
# (build/generated/include: scripts/build.sh); installs clang and libc++ (Debian's) when missing.
# Exits 1 naming each header that does not compile alone.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/apt_ensure.sh clang libc++-14-dev libc++abi-14-dev
cxx=(clang++ -stdlib=libc++)
gen=build/generated/include
[ -f "$gen/fluid/slots.h" ] || { echo "check_headers: no $gen/fluid/slots.h; run scripts/build.sh first" >&2; exit 1; }
includes=(-Icore/include -Isimulation/include -Ibackend_vulkan/include -Irender_vulkan/include -I"$gen"
          -Ibuild/backend_vulkan/generated)
failed=0
check() {  # check HEADER: 0 if it compiles alone
  printf '#include "%s"\n' "$1" | "${cxx[@]}" -std=c++20 -fsyntax-only -x c++ "${includes[@]}" - 2> "$2"
}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
headers=()
for dir in core simulation backend_vulkan render_vulkan; do
  for h in "$dir"/include/fluid/*.h; do headers+=("fluid/$(basename "$h")"); done
done
jobs="${FLUID_JOBS:-$(nproc)}"
i=0
for h in "${headers[@]}"; do
  log="$tmp/$(basename "$h").log"
  ( check "$h" "$log" || { echo "check_headers: $h does not compile alone:" >&2; head -n 5 "$log" >&2; touch "$log.failed"; } ) &
  i=$((i + 1))
  if [ $((i % jobs)) -eq 0 ]; then wait; fi
done
wait
failed=$(find "$tmp" -name '*.failed' | wc -l)
if [ "$failed" -ne 0 ]; then
  echo "check_headers: $failed of ${#headers[@]} headers do not compile alone" >&2
  exit 1
fi
echo "check_headers: all ${#headers[@]} public headers compile alone"
