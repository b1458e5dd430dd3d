#!/usr/bin/env bash
# The core and the CPU reference under AddressSanitizer and UndefinedBehaviorSanitizer: builds
# the core and validation tests in build-asan/ (scripts/asan_configure.sh: clang, -O1, no Vulkan;
# the build the fuzz targets share) and runs them; any finding (an invalid access, a leak,
# undefined behaviour) fails the test that hit it.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/asan_configure.sh > /dev/null
cmake --build build-asan --parallel "$(nproc)" --target fluid_tests_core fluid_tests_validation
export ASAN_OPTIONS=detect_leaks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# All of them but the five whole-run validations (a dam break, two hydrostatic columns, a still
# tank, a sloshing tank: 50-80 s or more each here under the sanitizers) and the DFSPH still
# tank's 2 s, which scripts/test.sh runs unsanitized; the CPU reference's step, DFSPH's included
# (its time-step test's collapsing column), runs here in the core tests, the validations'
# measuring in the others.
ctest --test-dir build-asan -R '^(core|validation):' \
      -E '^(validation:(dam break validation|hydrostatic validation|hydrostatic column|still tank|sloshing validation):|core:DFSPH: a still tank)' \
      --output-on-failure --timeout 600 -j "$(nproc)"
