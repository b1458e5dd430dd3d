// vulkan_backend.h - lowers a Plan to Vulkan compute: buffers (and the terrain's maps as sampled
// images with their sampler), descriptor sets and one compute pipeline per pass, a barrier
// between passes, GPU timestamps per pass. Loaded through volk, so the binary runs (and reports
// a clear error) on machines without a Vulkan loader or device.
#pragma once

#include "fluid/gpu_backend.h"
#include "fluid/image.h"
#include "fluid/vulkan_context.h"

#include <glm/mat4x4.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace fluid {

class VulkanError : public DeviceError {
 public:
  using DeviceError::DeviceError;
};

// No Vulkan loader, no instance, or no device with a compute queue (DeviceError::unavailable).
class NoVulkanDeviceError : public VulkanError {
 public:
  explicit NoVulkanDeviceError(const std::string& what) : VulkanError(what, Kind::Unavailable) {}
};

// The scene's buffers do not fit the device's limits or memory; thrown before anything is
// allocated (DeviceError::unavailable).
class DeviceCapacityError : public VulkanError {
 public:
  explicit DeviceCapacityError(const std::string& what) : VulkanError(what, Kind::Unavailable) {}
};

struct VulkanOptions {
  // The device to run on, shared with the other parts of the program (vulkan_context.h); when
  // null, a context of its own is made with the two options below.
  std::shared_ptr<VulkanContext> context;
  bool validation = false;   // enable VK_LAYER_KHRONOS_validation and collect its messages
  int device_index = -1;     // physical device to use; -1 picks discrete > integrated > others
  double timeout_s = 120.0;  // a submission not done by then is an error, not a hang
  // The device memory this backend may hold, bytes (its buffers, textures and staging); an
  // allocation past it fails as the device's own VK_ERROR_OUT_OF_DEVICE_MEMORY would (a
  // DeviceCapacityError naming the buffer, everything made so far released). Default: no bound
  // but the device's. For a host that shares the device, and for testing the failure path.
  std::optional<std::uint64_t> memory_budget;
  // Fault injection: the backend's n-th submission (from 1) fails as one on a lost device does
  // (VK_ERROR_DEVICE_LOST, the device then treated as lost), for testing what a run keeps.
  std::optional<std::uint64_t> lose_device_at;
};

// The embedded SPIR-V (generated at build time): every pass's, from the one HLSL source of
// shaders_hlsl/ (its table, Shaders.cmake); and the geometry-shader route's stages, GLSL
// (shaders_glsl/: SurfacePoints, SurfaceGeometry, SurfaceShade), for transform feedback.
std::span<const std::uint32_t> hlsl_spirv(ShaderId id);
std::span<const std::uint32_t> glsl_spirv(ShaderId id);

class VulkanBackend final : public GpuBackend {
 public:
  VulkanBackend(Plan plan, const VulkanOptions& options = {});
  ~VulkanBackend() override;
  VulkanBackend(const VulkanBackend&) = delete;
  VulkanBackend& operator=(const VulkanBackend&) = delete;

  std::string name() const override;  // "vulkan"
  std::string device_name() const override;
  // The particles and the surface mesh as VkBuffers of the backend's context (Backend::DeviceBuffers).
  bool has_device_buffers() const override { return true; }
  DeviceBuffers surface_on_device() override;
  DeviceBuffers particles_on_device() override;

  // The same surface by the paper's route: the surface passes up to the field, then marching
  // cubes in a geometry shader, its triangles captured by transform feedback. Triangle i (vertices
  // 3i..3i+2, not welded) is triangle i of extract_surface(). Throws VulkanError where the device
  // lacks geometry shaders or transform feedback (has_geometry_shader_route()).
  SurfaceMesh surface_geometry_shader() override;
  bool has_geometry_shader_route() const override;
  // The same route drawn, as the paper draws it: the geometry stage's triangles rasterised
  // through view_proj (world to Vulkan clip space, camera.h) with depth test and shaded with a
  // directional light, over `background` (RGBA in [0, 1]); the picture read back.
  Image draw_surface_geometry_shader(const glm::dmat4& view_proj, std::uint32_t width, std::uint32_t height,
                                     const std::array<float, 4>& background = {0.8f, 0.86f, 0.92f, 1.0f});

  // Every message the validation layer sent on the backend's context since it was made (empty
  // without validation).
  std::vector<std::string> validation_messages() const;
  // The device it runs on.
  const std::shared_ptr<VulkanContext>& context() const;

 protected:
  // The device interface (gpu_backend.h).
  void upload(ResourceId id, const std::vector<std::byte>& bytes, std::uint64_t offset) override;
  std::vector<std::byte> download(ResourceId id, std::optional<std::uint64_t> limit) override;
  void run(std::size_t begin, std::size_t end) override;
  void run_step() override;
  gpu::StepState step_state() override;
  void resize(ResourceId id, std::uint64_t count) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fluid
