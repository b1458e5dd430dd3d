#!/usr/bin/env bash
# Cross-compiles the Windows programs on Debian 12 with mingw-w64 (POSIX threads), into
# build-mingw/: fluid_core, the Direct3D 11 backend with its shaders compiled to DXBC at build
# time (vkd3d-compiler 2.1, scripts/install_vkd3d.sh), fluidsim.exe and fluid_tests_d3d11.exe.
# Vulkan off (no Windows loader here), PNG off (Debian has no mingw libpng); executables are
# linked statically and run alone. Installs its packages first (sudo when not root).
#
# --wine: then runs them under Wine (Debian's wine64 over llvmpipe, in a virtual X display; a
# fresh prefix in build-mingw/wine-prefix):
#   1. the build-time compile must stop at a broken shader, naming it and the compiler's message;
#   2. the whole of fluid_tests_d3d11.exe (every test case: every pass against the CPU reference,
#      runs, the surface, the geometry route, emission, buffer growth, the errors) must pass;
#   3. fluidsim.exe --backend d3d11 runs a small scene (WCSPH, then DFSPH), and `fluidsim compare` holds its outputs
#      against the same run on cpu and, where build/ has it, vulkan (build/apps/fluidsim, the
#      Linux build of scripts/build.sh).
# Logs: build-mingw/wine-logs/.
set -euo pipefail
cd "$(dirname "$0")/.."
wine_run=0
if [ "${1:-}" = "--wine" ]; then wine_run=1; fi
packages=(g++-mingw-w64-x86-64-posix mingw-w64-x86-64-dev cmake ninja-build cpp
          libglm-dev nlohmann-json3-dev libcli11-dev catch2 libtinyobjloader-dev debian-archive-keyring)
if [ $wine_run -eq 1 ]; then packages+=(wine wine64 libwine xvfb xauth); fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
vkd3d=$(bash scripts/install_vkd3d.sh | tail -n 1)
jobs="${FLUID_JOBS:-$(nproc)}"
# The shaders' bindings table (fluid/shader_bindings.h) is made by a build tool that must run on
# this machine: the native build's (build/, scripts/build.sh), made here if it is not there.
if [ ! -f build/build.ninja ]; then
  bash scripts/install_deps.sh
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
cmake --build build --parallel "$jobs" --target fluid_shader_bindings_table
# The installed package with D3D11 on (Vulkan off), configured natively as a Windows build is: an
# exported target whose include path lies in the source or build tree stops this configure
# ("INTERFACE_INCLUDE_DIRECTORIES property contains path ..."). (The cross build below has no
# install rules: its header-only libraries are the build machine's.)
rm -rf build-d3d11-export
mkdir -p build-d3d11-export
cmake -S . -B build-d3d11-export -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLUID_BUILD_D3D11=ON -DFLUID_BUILD_VULKAN=OFF \
      -DFLUID_BUILD_TESTS=OFF -DFLUID_HLSL_COMPILER="$vkd3d" > build-d3d11-export/configure.log 2>&1 ||
  { cat build-d3d11-export/configure.log >&2; echo "cross_build: the D3D11 package's export does not configure" >&2; exit 1; }
echo "cross_build: the D3D11 package's export configures (install(EXPORT) with D3D11 on)"
rm -rf build-d3d11-export
cmake -S . -B build-mingw -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DFLUID_SHADER_BINDINGS_SOURCE="$PWD/build/generated/shader_bindings.cpp" \
      -DCMAKE_TOOLCHAIN_FILE=cmake/mingw-w64.cmake -DFLUID_HLSL_COMPILER="$vkd3d" \
      -DFLUID_BUILD_D3D11=ON -DFLUID_BUILD_VULKAN=OFF -DFLUID_WITH_PNG=OFF -DFLUID_BUILD_TESTS=ON
cmake --build build-mingw --parallel "$jobs" --target fluid_core fluid_d3d11 fluidsim fluid_tests_d3d11
ls -l build-mingw/apps/fluidsim.exe build-mingw/tests/fluid_tests_d3d11.exe
[ $wine_run -eq 1 ] || exit 0

logs=build-mingw/wine-logs
rm -rf "$logs"
mkdir -p "$logs"

# ---- 1. a broken shader stops the build-time compile, named -------------------------------------
rc=0
cmake -DFLUID_DXBC_MODE=compile -DFLUID_DXBC_COMPILER="$vkd3d" -DFLUID_DXBC_KIND=vkd3d -DFLUID_DXBC_CPP="$(command -v cpp)" \
      -DFLUID_DXBC_SOURCE="$PWD/tests/d3d11/hlsl/broken.hlsl" -DFLUID_DXBC_PROFILE=cs_5_0 \
      "-DFLUID_DXBC_INCLUDES=$PWD/shaders_hlsl,$PWD/core/include,$PWD/build-mingw/generated/include" -DFLUID_DXBC_OUT="$PWD/$logs/broken.dxbc" \
      -P cmake/FluidDxbc.cmake > "$logs/broken.txt" 2>&1 || rc=$?
cat "$logs/broken.txt"
if [ $rc -eq 0 ] || ! grep -q "broken.hlsl (cs_5_0) does not compile" "$logs/broken.txt" ||
   ! grep -q "undefined_thing" "$logs/broken.txt" || [ -e "$logs/broken.dxbc" ]; then
  echo "wine: the build-time compile did not report tests/d3d11/hlsl/broken.hlsl as it should" >&2
  exit 1
fi
echo "wine: the build-time compile stops at a broken shader and names it"

# ---- Wine ---------------------------------------------------------------------------------------
export WINEPREFIX="$PWD/build-mingw/wine-prefix" WINEARCH=win64 WINEDEBUG=-all WINEDLLOVERRIDES="mscoree,mshtml="
if [ ! -f "$WINEPREFIX/system.reg" ]; then
  wineboot -i > "$logs/wineboot.txt" 2>&1
  wineserver -w
fi
# Wine's d3d11 needs an X display; output goes to files (a lingering winedevice.exe can hold a
# pipe open), and wineserver -w waits for every Wine process between runs.
run_wine() {  # run_wine SECONDS LOG EXE ARGS...: the exit code of the program
  local limit=$1 log=$2
  shift 2
  local rc=0
  timeout "$limit" xvfb-run -a -s "-screen 0 1024x768x24" wine "$@" > "$log" 2>&1 || rc=$?
  wineserver -k 2>/dev/null || true
  wineserver -w
  tr -d '\r' < "$log" > "$log.txt"
  return $rc
}

# ---- 2. the whole D3D11 test executable ----------------------------------------------------------
start=$(date +%s)
rc=0
run_wine 1500 "$logs/tests" build-mingw/tests/fluid_tests_d3d11.exe --durations yes || rc=$?
grep -v "^[0-9.]* s: " "$logs/tests.txt" | tail -n 40
echo "wine: fluid_tests_d3d11.exe took $(( $(date +%s) - start )) s (exit $rc); per test case:"
grep -E "^[0-9.]+ s: " "$logs/tests.txt" || true
[ $rc -eq 0 ] || { echo "wine: fluid_tests_d3d11.exe failed (exit $rc); see $logs/tests.txt" >&2; exit 1; }
grep -Eq "^All tests passed \([0-9]+ assertions in [0-9]+ test cases\)" "$logs/tests.txt" ||
  { echo "wine: fluid_tests_d3d11.exe did not report every test case passed" >&2; exit 1; }

# ---- 3. fluidsim on d3d11 against cpu and vulkan --------------------------------------------------
# The WCSPH scene, then its DFSPH copy (the solves' loops on D3D11's indirect dispatches).
linux=build/apps/fluidsim
if [ ! -x "$linux" ]; then
  echo "wine: $linux is missing: run scripts/build.sh first for the comparison with cpu and vulkan" >&2
  exit 1
fi
out=build-mingw/wine-out
rm -rf "$out"
for run in backend_compare:200 backend_compare_dfsph:100; do
  name=${run%%:*}
  steps=${run##*:}
  scene=scenes/validation/$name.json
  rc=0
  run_wine 600 "$logs/fluidsim_$name" build-mingw/apps/fluidsim.exe run "$scene" --backend d3d11 --steps $steps \
    --out "$out/$name/d3d11" || rc=$?
  cat "$logs/fluidsim_$name.txt"
  [ $rc -eq 0 ] || { echo "wine: fluidsim.exe --backend d3d11 failed on $name (exit $rc)" >&2; exit 1; }
  "$linux" run "$scene" --backend cpu --steps $steps --out "$out/$name/cpu"
  "$linux" compare "$scene" "$out/$name/cpu" "$out/$name/d3d11"
  if "$linux" run "$scene" --backend vulkan --steps $steps --out "$out/$name/vulkan"; then
    "$linux" compare "$scene" "$out/$name/vulkan" "$out/$name/d3d11"
  else
    echo "wine: no Vulkan device here; d3d11 compared with cpu only"
  fi
done
echo "wine: passed"
