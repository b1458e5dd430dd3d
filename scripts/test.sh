#!/usr/bin/env bash
# Build, then run the whole test suite (CTest; the Vulkan tests run with the Khronos validation
# layer on, on whatever Vulkan device is present: lavapipe on a machine without a GPU).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure --timeout 600 -j "$(nproc)"
