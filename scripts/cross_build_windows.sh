#!/usr/bin/env bash
# Cross-compiles the Windows programs on Debian 12 with mingw-w64 (POSIX threads), into
# build-mingw/: fluid_core, the Direct3D 11 backend, fluidsim.exe (--backend d3d11 [--warp])
# and fluid_tests_d3d11.exe (the D3D11 backend against the CPU reference; run it on Windows).
# Vulkan off (no Windows loader here), PNG off (Debian has no mingw libpng); executables are
# linked statically and run alone. Installs its packages first (sudo when not root).
#
# --wine: then a smoke test under Wine (Debian's wine64, in a virtual X display; a fresh prefix
# in build-mingw/wine-prefix, about 15 s): fluidsim.exe --backend d3d11 must create a device
# (Wine's d3d11 over llvmpipe) and then either run or stop at the first shader with a message
# naming it (Wine 8's D3DCompile compiles no compute shader: nothing of the passes can run
# here); and the tests that need no compiled shader (the embedded table, the device errors).
set -euo pipefail
cd "$(dirname "$0")/.."
wine_smoke=0
if [ "${1:-}" = "--wine" ]; then wine_smoke=1; fi
packages=(g++-mingw-w64-x86-64-posix mingw-w64-x86-64-dev cmake ninja-build
          libglm-dev nlohmann-json3-dev libcli11-dev catch2 libtinyobjloader-dev)
if [ $wine_smoke -eq 1 ]; then packages+=(wine wine64 libwine xvfb xauth); fi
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
jobs="${FLUID_JOBS:-$(nproc)}"
cmake -S . -B build-mingw -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_TOOLCHAIN_FILE=cmake/mingw-w64.cmake \
      -DFLUID_BUILD_D3D11=ON -DFLUID_BUILD_VULKAN=OFF -DFLUID_WITH_PNG=OFF -DFLUID_BUILD_TESTS=ON
cmake --build build-mingw --parallel "$jobs" --target fluid_core fluid_d3d11 fluidsim fluid_tests_d3d11
ls -l build-mingw/apps/fluidsim.exe build-mingw/tests/fluid_tests_d3d11.exe
[ $wine_smoke -eq 1 ] || exit 0

# ---- the smoke test under Wine ------------------------------------------------------------------
export WINEPREFIX="$PWD/build-mingw/wine-prefix" WINEARCH=win64 WINEDEBUG=-all WINEDLLOVERRIDES="mscoree,mshtml="
logs=build-mingw/wine-logs
mkdir -p "$logs"
if [ ! -f "$WINEPREFIX/system.reg" ]; then
  wineboot -i > "$logs/wineboot.txt" 2>&1
  wineserver -w
fi
# Wine's d3d11 needs an X display; output goes to files (a lingering winedevice.exe can hold a
# pipe open), and wineserver -w waits for every Wine process between runs.
run_wine() {  # run_wine LOG EXE ARGS...: the exit code of the program
  local log=$1
  shift
  local rc=0
  timeout 120 xvfb-run -a -s "-screen 0 1024x768x24" wine "$@" > "$log" 2>&1 || rc=$?
  wineserver -w
  tr -d '\r' < "$log" > "$log.txt"
  return $rc
}
rc=0
run_wine "$logs/fluidsim" build-mingw/apps/fluidsim.exe run scenes/dam_break.json --backend d3d11 --steps 2 \
  --out build-mingw/wine-out || rc=$?
cat "$logs/fluidsim.txt"
if grep -Eq "dam_break: d3d11 on .* 2 steps" "$logs/fluidsim.txt"; then
  echo "wine smoke: fluidsim ran 2 steps on D3D11"
elif [ $rc -eq 4 ] && grep -Eq "shader '[a-z_]+' \([a-z_.]+hlsl, cs_5_0\) does not compile" "$logs/fluidsim.txt"; then
  echo "wine smoke: fluidsim made a D3D11 device and stopped at the first shader Wine cannot compile, naming it"
else
  echo "wine smoke: fluidsim --backend d3d11 failed unexpectedly (exit $rc)" >&2
  exit 1
fi
rc=0
run_wine "$logs/tests" build-mingw/tests/fluid_tests_d3d11.exe "every shader of the plan is embedded" || rc=$?
cat "$logs/tests.txt"
[ $rc -eq 0 ] || { echo "wine smoke: the embedded-shader test failed" >&2; exit 1; }
for section in "an adapter index beyond the machine's" "WARP and an adapter index together" "a missing include is named"; do
  rc=0
  run_wine "$logs/section" build-mingw/tests/fluid_tests_d3d11.exe "D3D11 device and shader errors are clear" \
    -c "$section" || rc=$?
  cat "$logs/section.txt"
  [ $rc -eq 0 ] || { echo "wine smoke: the test section '$section' failed" >&2; exit 1; }
done
echo "wine smoke: passed"
