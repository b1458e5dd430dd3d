#!/usr/bin/env bash
# The core and the CPU reference under AddressSanitizer and UndefinedBehaviorSanitizer: configures
# build-asan/ (no Vulkan, FLUID_SANITIZE=ON, RelWithDebInfo at -O0), builds the core and validation
# tests, and runs them; any finding (an invalid access, a leak, undefined behaviour) fails the
# test that hit it. Needs what scripts/install_deps.sh installs (.ci/run runs scripts/test.sh first).
set -euo pipefail
cd "$(dirname "$0")/.."
# -O0 -g1 (line tables): the quickest to compile, stack traces with lines. On 2 idle cores the
# whole script took 3 min 50 s (the tests 13 s of it).
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O0 -g1 -DNDEBUG" \
      -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O0 -g1 -DNDEBUG" -DFLUID_BUILD_VULKAN=OFF -DFLUID_SANITIZE=ON
cmake --build build-asan --parallel "$(nproc)" --target fluid_tests_core fluid_tests_validation
export ASAN_OPTIONS=detect_leaks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# All of them but the five whole-run validations (a dam break, two hydrostatic columns, a still
# tank, a sloshing tank: 50-80 s or more each here under the sanitizers at -O1) and the DFSPH
# still tank's 2 s (514 s here), which scripts/test.sh runs unsanitized; the CPU reference's step,
# DFSPH's included (its time-step test's collapsing column), runs here in the core tests, the
# validations' measuring in the others.
ctest --test-dir build-asan -R '^(core|validation):' \
      -E '^(validation:(dam break validation|hydrostatic validation|hydrostatic column|still tank|sloshing validation):|core:DFSPH: a still tank)' \
      --output-on-failure --timeout 600 -j "$(nproc)"
