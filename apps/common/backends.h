// backends.h - pick a backend by name: "cpu" (the double-precision reference), "vulkan", or
// "vulkan-hlsl" (the Vulkan backend running the HLSL tree, compiled by glslang).
#pragma once

#include "fluid/backend.h"

#include <memory>
#include <string>
#include <vector>

namespace fluid {

struct BackendOptions {
  bool validation = false;  // Vulkan: enable the Khronos validation layer; D3D11: the debug layer
  int device_index = -1;    // Vulkan: physical device; D3D11: DXGI adapter; -1 picks the best / default
  bool warp = false;        // D3D11: the WARP software device
  std::string shader_dir{};  // D3D11: <stem>.dxbc files here replace the build's shaders (development)
};

std::vector<std::string> backend_names();

// The height map of the scene's terrain for a run on `backend`: a mesh with "render": "gpu"
// is rendered by the Vulkan graphics pipeline (as the paper does) when the backend is a Vulkan
// one; everything else is built on the CPU (build_height_field). Empty without a terrain.
HeightField terrain_for(const Scene& scene, const std::string& backend, const BackendOptions& options = {});
// Throws std::invalid_argument naming the allowed backends for an unknown name, and the
// backend's own errors (e.g. NoVulkanDeviceError) when it cannot start.
std::unique_ptr<Backend> make_backend(const std::string& name, Plan plan, const BackendOptions& options = {});

}  // namespace fluid
