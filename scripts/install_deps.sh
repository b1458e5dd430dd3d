#!/usr/bin/env bash
# Installs every Debian 12 package that the build, the tests and the apps need.
# Safe to run again: apt-get skips what is already there.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config
  libvulkan-dev libvulkan-volk-dev vulkan-validationlayers mesa-vulkan-drivers vulkan-tools
  glslang-tools spirv-tools
  libglm-dev catch2 nlohmann-json3-dev libcli11-dev libpng-dev libtinyobjloader-dev
  libglfw3-dev libstb-dev xvfb xauth
  gnuplot-nox ffmpeg python3
)
bash "$(dirname "$0")/apt_ensure.sh" "${packages[@]}"
