// backends.h - pick a backend by name: "cpu" (the double-precision reference), "vulkan", or
// "d3d11" (where built).
#pragma once

#include "fluid/backend.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

struct ID3D11Device;         // d3d11.h
struct ID3D11DeviceContext;  // d3d11.h

namespace fluid {

class VulkanContext;  // fluid/vulkan_context.h

struct BackendOptions {
  bool validation = false;   // Vulkan: enable the Khronos validation layer; D3D11: the debug layer
  int device_index = -1;     // Vulkan: physical device; D3D11: DXGI adapter; -1 picks the best / default
  bool warp = false;         // D3D11: the WARP software device
  std::string shader_dir{};  // D3D11: <stem>.dxbc files here replace the build's shaders (development)
  // Vulkan: the device to run on and to bake a "gpu" terrain on, shared with the rest of the
  // program (e.g. the viewer's window device); null: each makes its own from validation and
  // device_index.
  std::shared_ptr<VulkanContext> vulkan_context{};
  // Direct3D 11: the host's device and immediate context to run on (D3D11Options::host_device,
  // host_context: what the host must know is there); null: a device of the backend's own.
  ID3D11Device* d3d11_device = nullptr;
  ID3D11DeviceContext* d3d11_context = nullptr;
  // Vulkan, fault injection: VulkanOptions::lose_device_at (fluidsim: the environment variable
  // FLUID_FAULT_LOSE_DEVICE_AT; docs/tests.md, "Faults").
  std::optional<std::uint64_t> vulkan_lose_device_at{};
};

std::vector<std::string> backend_names();

// The scene's height map, the same for every backend (what a Simulation runs on): a mesh with
// "render": "gpu" is rendered by the Vulkan height renderer whenever this build has the Vulkan
// backend, whatever backend then runs the liquid; every other terrain is built on the CPU
// (build_height_field). Empty without a terrain. Throws NoVulkanDeviceError (Vulkan built, no
// device) or std::runtime_error (Vulkan left out of the build) for a "gpu" mesh, each saying
// that "render": "cpu" rasterises it on the CPU instead; load_obj's errors for a bad mesh file.
HeightField bake_terrain(const Scene& scene, const BackendOptions& options = {});
// The height map by the route a backend named `backend` once took: the Vulkan renderer for a
// "gpu" mesh on a Vulkan backend, the CPU otherwise. For tests that compare the two routes
// (terrain_for(scene, "cpu") is the CPU rasteriser's map); a run uses bake_terrain.
HeightField terrain_for(const Scene& scene, const std::string& backend, const BackendOptions& options = {});
// Throws std::invalid_argument "unknown backend 'NAME' (allowed: cpu, vulkan, ...)" unless
// `name` is one of backend_names().
void check_backend_name(const std::string& name);
// Throws std::invalid_argument naming the allowed backends for an unknown name, and the
// backend's own errors (e.g. NoVulkanDeviceError) when it cannot start.
std::unique_ptr<Backend> make_backend(const std::string& name, Plan plan, const BackendOptions& options = {});

}  // namespace fluid
