#!/usr/bin/env bash
# Installs the Debian packages (scripts/install_deps.sh) and builds into build/ (Release).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build --parallel "$(nproc)"
