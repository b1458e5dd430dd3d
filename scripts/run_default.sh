#!/usr/bin/env bash
# The main job: build, then simulate the default scene (scenes/dam_break.json) end to end on
# Vulkan and write its outputs to out/dam_break/ (stats.csv, summary.json, particles_*.ply, the
# surface meshes surface_*.obj/.ply and a picture per output, frame_*.png).
# Extra arguments go to `fluidsim run`, e.g. --backend cpu or --time 0.5.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/apps/fluidsim run scenes/dam_break.json --out out/dam_break --render "$@"
