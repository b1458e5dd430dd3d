// scene_render.h - pictures of a scene on the Vulkan graphics pipeline: the terrain (or the
// domain's floor), the liquid's surface mesh, the particles and the domain's edges, through a
// perspective camera. SceneRenderer draws offscreen and reads the pixels back; the drawing
// itself (scene_draw.h) is shared with the interactive viewer, which draws into a swapchain
// instead.
#pragma once

#include "fluid/camera.h"
#include "fluid/image.h"
#include "fluid/surface.h"
#include "fluid/terrain.h"
#include "fluid/vulkan_backend.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace fluid {

// What to draw: plain host data, read during the call that takes it (nothing is kept).
struct RenderInput {
  Box domain;                                        // the box: its edges, its floor, the clip range
  const HeightField* terrain = nullptr;              // null or empty: the domain's floor
  const SurfaceMesh* surface = nullptr;              // null: no surface
  const std::vector<Particle>* particles = nullptr;  // null: no particles
  // Or the surface and the particles where the simulation keeps them: the buffers of a
  // VulkanBackend on the renderer's own context (Backend::surface_on_device, particles_on_device;
  // VulkanOptions::context), drawn without a readback under the same toggles. Null: none.
  const Backend::DeviceBuffers* device = nullptr;
  Camera camera;
  glm::dvec3 light = camera_light(Camera{{1.0, 1.0, 1.0}, {0.0, 0.0, 0.0}});  // unit, towards the sun
  bool show_terrain = true;                                                   // false: the floor instead of the terrain
  bool show_surface = true;
  bool show_particles = false;
  bool show_box = true;           // the domain's twelve edges
  double particle_radius = 0.01;  // m, the spheres' radius
  double speed_max = 1.0;         // m/s at the red end of the speed colour ramp
};

// The input a scene asks for (its render.* toggles and camera, the light of that camera
// (camera_light; a viewer that moves the camera keeps it), the particles at half a spacing's
// radius, the ramp up to the speed of a fall through the domain's height) over the given data.
RenderInput scene_render_input(const Scene& scene, const HeightField* terrain, const SurfaceMesh* surface,
                               const std::vector<Particle>* particles);

// Ends the renderer's "no device" errors (and those of a context made for pictures).
extern const char* const kPictureNoDeviceHint;

// An offscreen renderer of width x height pixels with an instance and device of its own (a
// graphics queue is all it needs, so it runs beside any simulation backend, the CPU one too).
// Throws NoVulkanDeviceError without a loader or device, DeviceCapacityError for a size beyond
// the device's images, VulkanError for a failed call, std::invalid_argument for a zero size.
class SceneRenderer {
 public:
  SceneRenderer(std::uint32_t width, std::uint32_t height, const VulkanOptions& options = {});
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // Draws the input and reads the picture back (RGBA8, rows top to bottom). Throws
  // std::invalid_argument for a surface mesh with an index out of range.
  Image render(const RenderInput& input);

  std::uint32_t width() const;
  std::uint32_t height() const;
  std::uint32_t samples() const;  // MSAA samples per pixel (4 where the device offers it)
  std::string device_name() const;
  double last_render_ms() const;  // wall time of the last render(): upload, draw, readback
  // Every message the validation layer sent since construction (empty without validation).
  std::vector<std::string> validation_messages() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fluid
