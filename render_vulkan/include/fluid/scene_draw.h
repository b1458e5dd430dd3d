// scene_draw.h - the scene renderer's drawing, shared by the offscreen SceneRenderer
// (scene_render.cpp) and the interactive viewer (apps/fluidview), which owns a swapchain: the
// render pass, the attachments, and the draws recorded into a caller's command buffer. Calls go
// through the device's table (vulkan_helpers.h); only Vulkan's types appear here.
#pragma once

#include "fluid/scene_render.h"
#include "fluid/vulkan_helpers.h"

#include <vulkan/vulkan.h>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace fluid::vk {

inline constexpr VkFormat kSceneDepthFormat = VK_FORMAT_D32_SFLOAT;
// The background, as displayed (the targets are UNORM; the shaders encode their own output).
inline constexpr std::array<float, 4> kBackground{0.80f, 0.85f, 0.90f, 1.0f};

// The most samples up to `wanted` that colour and depth attachments both offer.
VkSampleCountFlagBits scene_samples(const VkPhysicalDeviceProperties& props, std::uint32_t wanted = 4);

// One subpass; attachment 0 is the single-sample picture (presented or read back), left in
// `final_layout`; 1 the depth; 2, when samples > 1, the multisampled colour resolved into 0.
// Everything is cleared on load.
VkRenderPass create_scene_render_pass(const Device& dev, VkFormat colour, VkSampleCountFlagBits samples,
                                      VkImageLayout final_layout);

// The depth (and multisampled colour) attachments of one size, and a framebuffer over each of
// the given pictures (the swapchain's images, or the offscreen one).
class SceneTargets {
 public:
  SceneTargets(const Device& dev, VkRenderPass pass, VkFormat colour, VkSampleCountFlagBits samples, VkExtent2D extent,
               std::span<const VkImageView> pictures);
  ~SceneTargets();
  SceneTargets(const SceneTargets&) = delete;
  SceneTargets& operator=(const SceneTargets&) = delete;
  VkFramebuffer framebuffer(std::size_t i) const { return framebuffers_.at(i); }
  VkExtent2D extent() const { return extent_; }
  std::uint32_t clear_value_count() const { return samples_ > VK_SAMPLE_COUNT_1_BIT ? 3u : 2u; }
  // For VkRenderPassBeginInfo, in attachment order.
  const VkClearValue* clear_values() const { return clear_.data(); }

 private:
  void destroy();
  Device dev_;
  VkSampleCountFlagBits samples_;
  VkExtent2D extent_;
  ImageResource depth_, multisampled_;
  std::vector<VkFramebuffer> framebuffers_;
  std::array<VkClearValue, 3> clear_{};
};

// A 2D overlay vertex (the viewer's text): pixels from the image's top-left corner, colour as
// r | g << 8 | b << 16 | a << 24.
struct OverlayVertex {
  float x = 0.0f, y = 0.0f;
  std::uint32_t rgba = 0;
};

// The liquid drawn where the simulation keeps it (RenderInput::device): its buffers, in world
// coordinates, with their counts. A null buffer or a zero count draws nothing.
struct DeviceDrawData {
  VkBuffer surface_vertices = VK_NULL_HANDLE;  // SurfaceVertex (interop.h), 32 bytes each
  VkBuffer surface_indices = VK_NULL_HANDLE;   // uint32, a triangle list
  std::uint32_t surface_index_count = 0;
  VkBuffer particles = VK_NULL_HANDLE;  // gpu::Particle, 32 bytes each
  std::uint32_t particle_count = 0;
};

// What a command buffer that draws RenderInput::device records before its render pass: the
// simulation's compute-shader writes made visible to the draw's vertex and index reads.
void record_device_data_barrier(const Device& dev, VkCommandBuffer cmd);

// The pipelines and host-visible vertex buffers of the scene; records its draws into a render
// pass instance made from create_scene_render_pass (same colour format and samples).
class SceneDraw {
 public:
  SceneDraw(const Device& dev, VkRenderPass pass, VkSampleCountFlagBits samples);
  ~SceneDraw();
  SceneDraw(const SceneDraw&) = delete;
  SceneDraw& operator=(const SceneDraw&) = delete;

  // Writes the vertex buffers from the input (growing them as needed): the device must be done
  // with every command recorded by record() before. The input's device buffers (RenderInput::
  // device) are drawn as they are when the recorded commands run. Throws std::invalid_argument for a
  // zero or non-finite light direction, or a surface mesh whose indices or normals do not match
  // its positions.
  void update(const RenderInput& input);
  // Triangles (three vertices each) drawn over the scene, alpha-blended; same rule as update().
  void set_overlay(std::span<const OverlayVertex> triangles, VkExtent2D extent);
  // The water's depth map seen from the light (its own render pass, for the liquid's shadow):
  // recorded outside and before the caller's render pass instance, in the same command buffer,
  // after record_device_data_barrier when the input has device buffers.
  void record_shadow(VkCommandBuffer cmd) const;
  // Viewport, scissor and draws, inside the caller's render pass instance (subpass 0), after
  // record_shadow.
  void record(VkCommandBuffer cmd, VkExtent2D extent) const;

 private:
  void destroy();
  void write(Buffer& b, VkBufferUsageFlags usage, const void* data, VkDeviceSize bytes);
  VkPipeline make_pipeline(const char* vert, const char* frag, VkPrimitiveTopology topology,
                           std::span<const VkVertexInputBindingDescription> bindings,
                           std::span<const VkVertexInputAttributeDescription> attributes, bool depth, bool blend,
                           VkPipelineLayout layout);

  void create_lighting();

  Device dev_;
  VkRenderPass pass_;
  VkSampleCountFlagBits samples_;
  // The lighting set (scene_frame.glsl): the water's depth map from the light with its pass,
  // the uniforms, the ground's heights.
  VkRenderPass shadow_pass_ = VK_NULL_HANDLE;
  ImageResource shadow_map_;
  VkFramebuffer shadow_framebuffer_ = VK_NULL_HANDLE;
  VkSampler shadow_sampler_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkDescriptorPool descriptor_pool_ = VK_NULL_HANDLE;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
  Buffer lighting_, ground_heights_;
  VkPipeline shadow_ = VK_NULL_HANDLE, device_shadow_ = VK_NULL_HANDLE;
  std::vector<VkShaderModule> modules_;
  VkPipelineLayout layout_ = VK_NULL_HANDLE, overlay_layout_ = VK_NULL_HANDLE;
  VkPipeline ground_ = VK_NULL_HANDLE, water_ = VK_NULL_HANDLE, lines_ = VK_NULL_HANDLE, sprites_ = VK_NULL_HANDLE,
             overlay_ = VK_NULL_HANDLE;
  // The same water and sprites from the simulation's buffers (DeviceDrawData's layouts).
  VkPipeline device_water_ = VK_NULL_HANDLE, device_sprites_ = VK_NULL_HANDLE;
  DeviceDrawData device_;
  Buffer ground_vertices_, ground_indices_, surface_vertices_, surface_indices_, particle_buffer_, box_buffer_,
      overlay_buffer_;
  std::uint32_t ground_index_count_ = 0, surface_index_count_ = 0, particle_count_ = 0, box_vertex_count_ = 0,
                overlay_vertex_count_ = 0;
  RenderInput view_;  // camera, domain and sizes of the last update (its pointers are not used)
};

}  // namespace fluid::vk
