// scene_draw.h - the scene renderer's drawing, shared by the offscreen SceneRenderer
// (scene_render.cpp) and the interactive viewer (apps/fluidview), which owns a swapchain: the
// render pass, the attachments, and the draws recorded into a caller's command buffer.
// Internal to backend_vulkan (volk types); the viewer links it through fluid_vulkan_internal.
#pragma once

#include "fluid/scene_render.h"

#include "fluid_volk.h"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace fluid::vk {

// The device a renderer draws on; device calls go through `d`, not volk's globals, which may
// belong to a live VulkanBackend.
struct DeviceContext {
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  const VolkDeviceTable* d = nullptr;
  const VkAllocationCallbacks* alloc = nullptr;  // of every object made on the device (VulkanContext::allocator)
  VkPhysicalDeviceProperties props{};
  VkPhysicalDeviceMemoryProperties memory{};
  bool full_draw_index_uint32 = false;  // enabled on the device
  std::string label() const { return "the device '" + std::string(props.deviceName) + "'"; }
};

// The drawing's view of a shared device: `context`'s, calling through `functions` (a copy of
// the context's table that the caller keeps alive).
inline DeviceContext device_context(const VulkanContext& context, const VolkDeviceTable* functions) {
  DeviceContext c;
  c.physical = context.physical_device();
  c.device = context.device();
  c.d = functions;
  c.alloc = context.allocator();
  c.props = context.properties();
  c.memory = context.memory_properties();
  c.full_draw_index_uint32 = context.full_draw_index_uint32();
  return c;
}

inline constexpr VkFormat kSceneDepthFormat = VK_FORMAT_D32_SFLOAT;
// The background, as displayed (the targets are UNORM; the shaders encode their own output).
inline constexpr std::array<float, 4> kBackground{0.80f, 0.85f, 0.90f, 1.0f};

// The most samples up to `wanted` that colour and depth attachments both offer.
VkSampleCountFlagBits scene_samples(const VkPhysicalDeviceProperties& props, std::uint32_t wanted = 4);

// One subpass; attachment 0 is the single-sample picture (presented or read back), left in
// `final_layout`; 1 the depth; 2, when samples > 1, the multisampled colour resolved into 0.
// Everything is cleared on load.
VkRenderPass create_scene_render_pass(const DeviceContext& dev, VkFormat colour, VkSampleCountFlagBits samples,
                                      VkImageLayout final_layout);

struct ImageResource {
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  void destroy(const DeviceContext& dev);
};
// A 2D image with its memory (device-local where offered) and a view of it.
ImageResource create_image(const DeviceContext& dev, VkExtent2D extent, VkFormat format, VkImageUsageFlags usage,
                           VkSampleCountFlagBits samples, VkImageAspectFlags aspect);

// The depth (and multisampled colour) attachments of one size, and a framebuffer over each of
// the given pictures (the swapchain's images, or the offscreen one).
class SceneTargets {
 public:
  SceneTargets(const DeviceContext& dev, VkRenderPass pass, VkFormat colour, VkSampleCountFlagBits samples,
               VkExtent2D extent, std::span<const VkImageView> pictures);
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
  DeviceContext dev_;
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
void record_device_data_barrier(const DeviceContext& dev, VkCommandBuffer cmd);

// The pipelines and host-visible vertex buffers of the scene; records its draws into a render
// pass instance made from create_scene_render_pass (same colour format and samples).
class SceneDraw {
 public:
  SceneDraw(const DeviceContext& dev, VkRenderPass pass, VkSampleCountFlagBits samples);
  ~SceneDraw();
  SceneDraw(const SceneDraw&) = delete;
  SceneDraw& operator=(const SceneDraw&) = delete;

  // Writes the vertex buffers from the input (growing them as needed): the device must be done
  // with every command recorded by record() before. The input's device buffers (RenderInput::
  // device) are drawn as they are when the recorded commands run. Throws std::invalid_argument for a surface
  // mesh whose indices or normals do not match its positions.
  void update(const RenderInput& input);
  // Triangles (three vertices each) drawn over the scene, alpha-blended; same rule as update().
  void set_overlay(std::span<const OverlayVertex> triangles, VkExtent2D extent);
  // Viewport, scissor and draws, inside the caller's render pass instance (subpass 0).
  void record(VkCommandBuffer cmd, VkExtent2D extent) const;

 private:
  void destroy();
  struct Buffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    void* mapped = nullptr;
    VkDeviceSize capacity = 0;
  };
  void write(Buffer& b, VkBufferUsageFlags usage, const void* data, VkDeviceSize bytes);
  void release(Buffer& b);
  VkPipeline make_pipeline(const char* vert, const char* frag, VkPrimitiveTopology topology,
                           std::span<const VkVertexInputBindingDescription> bindings,
                           std::span<const VkVertexInputAttributeDescription> attributes, bool depth, bool blend,
                           VkPipelineLayout layout);

  DeviceContext dev_;
  VkRenderPass pass_;
  VkSampleCountFlagBits samples_;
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
