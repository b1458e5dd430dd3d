// vulkan_backend_impl.h - the Vulkan backend's device state (VulkanBackend::Impl), shared by
// its sources: vulkan_backend.cpp (the device, command recording and submission, the backend's
// interface), vulkan_resources.cpp (buffers, textures, samplers and transfers),
// vulkan_pipelines.cpp (descriptors, each module's check against its pass, the compute
// pipelines) and vulkan_geometry.cpp (the geometry-shader route: transform feedback, and the
// route drawn).
#pragma once

#include "fluid/vulkan_backend.h"

#include "fluid/layout.h"
#include <glm/mat4x4.hpp>
#include "vk_check.h"
#include "vk_instance.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

namespace fluid {

struct VulkanBackend::Impl {
  struct Buffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkDeviceSize size = 0;
    void* mapped = nullptr;
    // A ResourceKind::Typed buffer's views, by TexelFormat, made when a binding first needs one.
    std::array<VkBufferView, kTexelFormatCount> views{};
  };

  // A ResourceKind::Texture2D: an optimally tiled image, only sampled (and copied to and from), in
  // VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL between transfers.
  using Texture = vk::ImageResource;  // the shared layer's image, memory and view

  struct Pipeline {
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkDescriptorSet set = VK_NULL_HANDLE;
  };

  static VkFormat vk_format(TexelFormat f);
  static const char* vk_format_name(VkFormat f);

  // The GpuBackend's plan, mesh capacities, lowered passes and timings (gpu_backend.h), which
  // this device lowers.
  const Plan& plan;
  const MeshCapacity& mesh;
  const std::vector<PassDesc>& lowered;
  std::vector<PassTiming>& timings;  // and the geometry-shader draw's last, when it is there
  const std::size_t n_step_passes;
  VulkanOptions options;

  // The device this backend runs on (options.context, or one of its own); declared first, so
  // that it outlives everything below made on it.
  std::shared_ptr<VulkanContext> context;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties props{};
  VkPhysicalDeviceMemoryProperties mem_props{};
  std::uint32_t queue_family = 0;
  std::uint32_t timestamp_bits = 0;
  VkDevice device = VK_NULL_HANDLE;
  const VkAllocationCallbacks* alloc = nullptr;  // the context's (a host's device: its allocator)
  VkQueue queue = VK_NULL_HANDLE;
  VkCommandPool pool = VK_NULL_HANDLE;
  // The device memory this backend holds, by allocation (options.memory_budget bounds the sum).
  std::unordered_map<VkDeviceMemory, VkDeviceSize> allocations;
  VkDeviceSize memory_live = 0;
  std::uint64_t submissions = 0;  // for options.lose_device_at
  // The step, recorded (record_step) and resubmitted: a segment up to the end of each DFSPH
  // solve's first loop_iterations[l] iterations, then the rest; a continuation of kContinuation
  // more iterations per solve, submitted while its check has not stopped it (run_step).
  struct StepSegment {
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    std::vector<std::size_t> sequence;  // lowered passes, in the order recorded
    std::uint32_t query_base = 0;       // its first timestamp
  };
  std::vector<StepSegment> segments, continuations;
  std::vector<std::uint32_t> loop_iterations, recent_most;
  std::uint32_t steps_since_adapt = 0;
  static constexpr std::uint32_t kFirstIterations = 3, kContinuation = 2, kAdaptSteps = 64;
  VkCommandBuffer once_cmd = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  VkQueryPool queries = VK_NULL_HANDLE;
  std::uint32_t step_query_base = 0;  // the segments' first timestamp
  VkDescriptorPool descriptor_pool = VK_NULL_HANDLE;

  std::array<Buffer, kResourceIdCount> buffers{};      // the plan's buffers
  std::array<Texture, kResourceIdCount> textures{};    // its textures
  std::array<VkSampler, kResourceIdCount> samplers{};  // its samplers
  Buffer staging;                                      // host-visible, as large as the largest buffer or texture
  Buffer step_out;  // host-visible copy of the step scalars, written at the end of each step
  std::vector<VkShaderModule> modules;
  // The step's passes, then the surface passes (if any): pipelines and timings are indexed alike.
  std::vector<Pipeline> pipelines;  // one per pass

  // The geometry-shader route (Plan::surface_geometry), where the device has geometry shaders
  // and transform feedback.
  bool gs_supported = false;
  std::string gs_missing;  // why not
  Pipeline gs;
  VkRenderPass gs_pass = VK_NULL_HANDLE;
  VkFramebuffer gs_framebuffer = VK_NULL_HANDLE;
  VkQueryPool xfb_query = VK_NULL_HANDLE;
  Buffer xfb;  // captured SurfaceVertex, 3 per triangle
  // The route drawn: colour and depth, the same geometry stage rasterised and shaded.
  VkRenderPass draw_pass = VK_NULL_HANDLE;
  VkPipeline draw_pipeline = VK_NULL_HANDLE;
  std::uint64_t xfb_vertices = 0;
  Impl(const Plan& p, const MeshCapacity& m, const std::vector<PassDesc>& passes, std::vector<PassTiming>& t,
       std::size_t n_step, const VulkanOptions& o);
  ~Impl();
  void release();

  // ---- instance and device (vulkan_backend.cpp) ---------------------------------------------

  void take_device();
  void check_capacity() const;
  void check_texture(const BufferDesc& b) const;
  void create_device();

  // ---- buffers (vulkan_resources.cpp) -----------------------------------------------------------

  std::uint32_t memory_type(std::uint32_t bits, VkMemoryPropertyFlags want) const;
  // `what` names the buffer or image in the error of an allocation that fails (the device's own
  // out-of-memory, or past options.memory_budget).
  VkDeviceMemory allocate(const VkMemoryRequirements& req, VkMemoryPropertyFlags want, const std::string& what);
  void forget_memory(VkDeviceMemory m);  // out of `allocations` (the memory freed by its owner)
  void free_memory(VkDeviceMemory m);
  Buffer make_buffer(VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible, const std::string& what);
  void destroy(Buffer& b);
  void make_image(Texture& img, VkFormat format, std::uint32_t width, std::uint32_t height, VkImageUsageFlags usage,
                  VkImageAspectFlags aspect, const std::string& what);
  void make_texture(Texture& img, const BufferDesc& d);
  void destroy(Texture& img);
  VkSampler make_sampler();
  void create_buffers();
  static VkBufferUsageFlags usage_of(const BufferDesc& d);

  Buffer& buf(ResourceId id) { return buffers[static_cast<std::size_t>(id)]; }
  void resize_buffer(ResourceId id, std::uint64_t count);

  // ---- pipelines (vulkan_pipelines.cpp) ---------------------------------------------------------

  VkDescriptorType descriptor_type(const Binding& b) const;
  void write_descriptor(VkDescriptorSet set, const Binding& b);
  VkBufferView view_of(const Binding& b);
  static bool geometry_route_stage(ShaderId id);
  static std::span<const std::uint32_t> spirv_of(ShaderId id);
  void check_modules() const;
  VkShaderModule module_for(ShaderId id);
  void create_pipelines();

  // ---- the geometry-shader route (vulkan_geometry.cpp) ------------------------------------------

  void create_geometry_pipeline();
  void grow_xfb(std::uint64_t vertices);
  SurfaceMesh surface_geometry_shader();

  static constexpr VkFormat kDrawColour = VK_FORMAT_R8G8B8A8_UNORM;
  // D32_SFLOAT where the device draws depth in it, else D16_UNORM (which every device must).
  VkFormat draw_depth = VK_FORMAT_D32_SFLOAT;

  struct Target {  // the images of one drawn picture, released by the destructor
    Impl& impl;
    Texture image[2]{};  // colour, depth
    VkFramebuffer framebuffer = VK_NULL_HANDLE;
    Buffer readback;
    ~Target() {
      vkDestroyFramebuffer(impl.device, framebuffer, impl.alloc);
      for (Texture& i : image) impl.destroy(i);
      impl.destroy(readback);
    }
  };
  Image draw_surface_geometry_shader(const glm::dmat4& view_proj, std::uint32_t width, std::uint32_t height,
                                     const std::array<float, 4>& background);

  // ---- command recording (vulkan_backend.cpp) ---------------------------------------------------

  static void compute_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags src_access,
                              VkPipelineStageFlags dst, VkAccessFlags dst_access);
  void record_passes(VkCommandBuffer cmd, std::size_t begin, std::size_t end);
  void record_dispatch(VkCommandBuffer cmd, std::size_t i, std::uint32_t query);
  void copy_step_out(VkCommandBuffer cmd);
  void collect_segment_timings(const StepSegment& seg, std::vector<bool>& seen);
  void run_step();
  void record_step();
  void submit_and_wait(VkCommandBuffer cmd);

  // Records a one-off command buffer, submits it and waits.
  template <class F>
  void run_once(F&& record) {
    VK_CHECK(vkResetCommandBuffer(once_cmd, 0));
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(once_cmd, &bi));
    record(once_cmd);
    VK_CHECK(vkEndCommandBuffer(once_cmd));
    submit_and_wait(once_cmd);
  }
  void collect_timing_at(std::uint32_t q, std::size_t t);
  void collect_timings(std::size_t begin, std::size_t end);

  // ---- transfers (vulkan_resources.cpp) ---------------------------------------------------------

  void upload(ResourceId id, const std::vector<std::byte>& bytes, VkDeviceSize offset = 0);
  std::vector<std::byte> download(ResourceId id, std::optional<VkDeviceSize> bytes = std::nullopt);
  static void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                            VkPipelineStageFlags src, VkAccessFlags src_access, VkPipelineStageFlags dst,
                            VkAccessFlags dst_access);
  VkBufferImageCopy texture_region(ResourceId id) const;
  void upload_texture(ResourceId id, const std::vector<std::byte>& bytes);
  void download_texture(ResourceId id);

  std::uint64_t handle(ResourceId id) { return reinterpret_cast<std::uint64_t>(buf(id).buffer); }
};

}  // namespace fluid
