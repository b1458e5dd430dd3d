#!/usr/bin/env bash
# Configures build-asan/ for scripts/sanitize.sh and scripts/fuzz.sh, one build for both: clang
# with AddressSanitizer, UndefinedBehaviorSanitizer and libFuzzer's coverage (FLUID_FUZZ=ON), the
# core, the CPU reference and the simulation library at -O1 with line tables, no Vulkan, no
# OpenMP (the CPU reference's loops serial). Installs clang, libFuzzer and the libraries the core
# needs (Debian's) when missing. Takes the native build's shader bindings table when there is one
# (build/generated/shader_bindings.cpp: no shader compile here).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/apt_ensure.sh clang libfuzzer-14-dev libclang-rt-14-dev nlohmann-json3-dev libpng-dev \
  libtinyobjloader-dev libglm-dev catch2 cmake ninja-build python3
bindings=()
[ -f build/generated/shader_bindings.cpp ] && bindings=(-DFLUID_SHADER_BINDINGS_SOURCE="$PWD/build/generated/shader_bindings.cpp")
CC=clang CXX=clang++ cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DFLUID_FUZZ=ON -DFLUID_BUILD_VULKAN=OFF -DFLUID_WITH_OPENMP=OFF -DFLUID_WERROR=OFF "${bindings[@]}"
