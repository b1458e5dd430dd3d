#!/usr/bin/env bash
# Formats the tracked C and C++ sources (*.h, *.cpp, *.c under core/, apps/, measure/, backend_*/, simulation/, tests/, examples/)
# in place with the repository's .clang-format (clang-format-14). `--check` changes nothing and
# fails, listing the files, if any would change. Shaders (HLSL, GLSL) are not formatted.
set -euo pipefail
cd "$(dirname "$0")/.."
CLANG_FORMAT="${CLANG_FORMAT:-clang-format-14}"
mapfile -t files < <(git ls-files -- 'core/*.h' 'core/*.cpp' 'core/*.c' 'apps/*.h' 'apps/*.cpp' 'apps/*.c' 'measure/*.h' 'measure/*.cpp' \
                       'backend_*/*.h' 'backend_*/*.cpp' 'backend_*/*.c' 'render_vulkan/*.h' 'render_vulkan/*.cpp' 'tools/*.h' 'tools/*.cpp' 'simulation/*.h' 'simulation/*.cpp' \
                       'tests/*.h' 'tests/*.cpp' 'tests/*.c' 'examples/*.h' 'examples/*.cpp')
existing=()
for f in "${files[@]}"; do [[ -f "$f" ]] && existing+=("$f"); done
if [[ "${1:-}" == "--check" ]]; then
  status=0
  for f in "${existing[@]}"; do
    if ! "$CLANG_FORMAT" --dry-run --Werror "$f" 2>/dev/null; then echo "$f"; status=1; fi
  done
  exit "$status"
fi
"$CLANG_FORMAT" -i "${existing[@]}"
echo "formatted ${#existing[@]} files"
