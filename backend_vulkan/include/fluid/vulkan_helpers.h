// vulkan_helpers.h - the small Vulkan layer every part that draws or copies builds on: checked
// calls, the device view objects are made on, a command context (pool, one command buffer, a
// fence: record, submit, wait), buffers (made, written through their mapping, read back from an
// image) and images, shader modules, and a graphics-pipeline builder.
//
// Every call goes through the function table of a VulkanContext (vulkan_context.h), so the
// helpers work on the library's own device and on a host's adopted one alike, and a host that
// links the system loader can use them beside its own calls. Only Vulkan's types appear here,
// never volk's. Each object is made and destroyed with Device::alloc.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

struct VolkDeviceTable;

namespace fluid {
class VulkanContext;
}

namespace fluid::vk {

// The name of a VkResult ("VK_ERROR_DEVICE_LOST"), and the VulkanError FLUID_VK_CHECK throws:
// the call's text, the result, and the file and line.
const char* result_name(VkResult r);
[[noreturn]] void fail(const char* call, VkResult r, const char* file, int line);

}  // namespace fluid::vk

// Every Vulkan call that returns a VkResult is checked: anything but VK_SUCCESS throws.
#define FLUID_VK_CHECK(call)                                                                            \
  do {                                                                                                  \
    const VkResult vk_check_result_ = (call);                                                           \
    if (vk_check_result_ != VK_SUCCESS) ::fluid::vk::fail(#call, vk_check_result_, __FILE__, __LINE__); \
  } while (0)

namespace fluid::vk {

// The device objects are made on; device calls go through `d` (a context's table), not volk's
// global functions, which may belong to another device.
struct Device {
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  const VolkDeviceTable* d = nullptr;
  const VkAllocationCallbacks* alloc = nullptr;  // of every object made on the device
  VkPhysicalDeviceProperties props{};
  VkPhysicalDeviceMemoryProperties memory{};
  bool full_draw_index_uint32 = false;  // enabled on the device
  std::string label() const { return "the device '" + std::string(props.deviceName) + "'"; }
};

// `context`'s device, calling through its table, with its allocation callbacks (a host may set
// alloc to its own for the objects it makes).
Device device_of(const VulkanContext& context);

// The first memory type among `bits` with all of `want`; VulkanError if there is none.
std::uint32_t memory_type(const VkPhysicalDeviceMemoryProperties& props, std::uint32_t bits,
                          VkMemoryPropertyFlags want);

// Memory for `req` with `want`, or without DEVICE_LOCAL where no such type has it all. Running
// out of memory throws DeviceCapacityError: "<what>: allocating N bytes failed with <result>".
VkDeviceMemory allocate(const Device& dev, const VkMemoryRequirements& req, VkMemoryPropertyFlags want,
                        const std::string& what);

// A layout change of a whole one-level, one-layer image (`aspect` colour or depth), with the
// accesses it orders; the caller records it with the stages.
inline VkImageMemoryBarrier layout_barrier(VkImage image, VkImageLayout from, VkImageLayout to,
                                           VkAccessFlags src_access, VkAccessFlags dst_access,
                                           VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT) {
  VkImageMemoryBarrier b{};
  b.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER;
  b.srcAccessMask = src_access;
  b.dstAccessMask = dst_access;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {aspect, 0, 1, 0, 1};
  return b;
}

// ---- command context -----------------------------------------------------------------------------

// A command pool on one queue's family, one primary command buffer from it, and a fence (made
// signalled when asked, for a loop that waits before it records). The context submits to the
// queue from the thread that made it.
class CommandContext {
 public:
  CommandContext(const Device& dev, VkQueue queue, std::uint32_t queue_family, bool fence_signalled = false);
  ~CommandContext();
  CommandContext(const CommandContext&) = delete;
  CommandContext& operator=(const CommandContext&) = delete;

  VkCommandBuffer cmd() const { return cmd_; }
  // Resets the command buffer (its last submission must be finished) and begins it for one submission.
  VkCommandBuffer begin();
  void end();
  // Resets the fence and submits the command buffer, after `wait` (at `wait_stage`) and
  // signalling `signal` when given.
  void submit(VkSemaphore wait = VK_NULL_HANDLE, VkPipelineStageFlags wait_stage = 0,
              VkSemaphore signal = VK_NULL_HANDLE);
  // Waits for the fence without a limit.
  void wait();
  // Submits and waits at most timeout_s. A lost device or a timeout sets `lost` (waiting for
  // idle could then block for ever); a timeout throws VulkanError saying that the GPU did not
  // finish `what`.
  void submit_and_wait(double timeout_s, const std::string& what, bool& lost);

 private:
  void release();
  Device dev_;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
};

// ---- buffers and images --------------------------------------------------------------------------

struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  void* mapped = nullptr;  // host-visible buffers: mapped for their lifetime
  VkDeviceSize size = 0;
};

// A buffer of `size` bytes (at least 4) with its memory: host-visible, coherent and mapped, or
// device-local. Running out of memory throws DeviceCapacityError beginning with `what`.
Buffer create_buffer(const Device& dev, VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible,
                     const std::string& what);
void destroy(const Device& dev, Buffer& b);  // idempotent

// Copies `bytes` into a host-visible buffer, first replacing it by one of the next power of two
// (from 4096) when it is smaller: the device must not be reading it. Nothing for zero bytes.
void upload(const Device& dev, Buffer& b, VkBufferUsageFlags usage, const void* data, VkDeviceSize bytes,
            const std::string& what);

// Records the copy of a whole one-level image (`aspect`, `extent`) into `buffer`, rows tightly
// packed, and the barrier that makes it visible to the host. The image is in `layout`; unless
// that is TRANSFER_SRC_OPTIMAL it moves there after `src_stages`' `src_access` and back after
// the copy.
void record_readback(const Device& dev, VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect,
                     VkExtent2D extent, VkBuffer buffer, VkImageLayout layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                     VkPipelineStageFlags src_stages = 0, VkAccessFlags src_access = 0);

struct ImageResource {
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  void destroy(const Device& dev);  // idempotent
};
// A 2D view of one level and layer of `image`.
VkImageView create_view(const Device& dev, VkImage image, VkFormat format, VkImageAspectFlags aspect);
// A 2D, optimally tiled image with its memory (device-local where offered) and a view of it.
// Running out of memory throws DeviceCapacityError beginning with `what`.
ImageResource create_image(const Device& dev, VkExtent2D extent, VkFormat format, VkImageUsageFlags usage,
                           VkSampleCountFlagBits samples, VkImageAspectFlags aspect, const std::string& what);

// An attachment cleared on load and stored, from UNDEFINED to `final_layout` (no stencil).
VkAttachmentDescription cleared_attachment(VkFormat format, VkImageLayout final_layout,
                                           VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT);
// A render pass of one subpass over `attachments`, ordered by `dependencies`.
VkRenderPass create_render_pass(const Device& dev, std::span<const VkAttachmentDescription> attachments,
                                const VkSubpassDescription& subpass,
                                std::span<const VkSubpassDependency> dependencies = {});

// A framebuffer of `pass` over `attachments` (in the pass's order), of one layer.
VkFramebuffer create_framebuffer(const Device& dev, VkRenderPass pass, std::span<const VkImageView> attachments,
                                 VkExtent2D extent);
VkSemaphore create_semaphore(const Device& dev);

// ---- pipelines -----------------------------------------------------------------------------------

VkShaderModule create_shader_module(const Device& dev, std::span<const std::uint32_t> code);
VkPipelineLayout create_pipeline_layout(const Device& dev, std::span<const VkPushConstantRange> push_constants = {},
                                        std::span<const VkDescriptorSetLayout> set_layouts = {});

// A graphics pipeline's state, zero-initialised as Vulkan's structures are (filled triangles, no
// culling, counter-clockwise fronts, one sample, no depth test), set piece by piece:
//   VkPipeline p = PipelineBuilder().stage(VK_SHADER_STAGE_VERTEX_BIT, vs).stage(..., fs)
//                      .vertex_input(bindings, attributes).depth(true, true, VK_COMPARE_OP_LESS)
//                      .build(dev, layout, pass);
// Viewport and scissor are dynamic unless fixed with viewport(); one colour attachment is
// written (all four channels) unless colour_attachments(0).
class PipelineBuilder {
 public:
  PipelineBuilder& stage(VkShaderStageFlagBits stage, VkShaderModule module);
  PipelineBuilder& vertex_input(std::span<const VkVertexInputBindingDescription> bindings,
                                std::span<const VkVertexInputAttributeDescription> attributes);
  PipelineBuilder& topology(VkPrimitiveTopology t);
  PipelineBuilder& viewport(VkExtent2D extent);  // fixed: the whole extent
  PipelineBuilder& samples(VkSampleCountFlagBits s);
  PipelineBuilder& depth(bool test, bool write, VkCompareOp op);
  PipelineBuilder& depth_clamp(bool on);
  // Nothing rasterised: the vertices are only captured (transform feedback).
  PipelineBuilder& rasterizer_discard(bool on);
  // Source-alpha blending of the colour; the alpha already there is kept.
  PipelineBuilder& alpha_blend(bool on);
  PipelineBuilder& colour_attachments(std::uint32_t n);  // 0 or 1
  VkPipeline build(const Device& dev, VkPipelineLayout layout, VkRenderPass pass, std::uint32_t subpass = 0) const;

 private:
  std::vector<VkPipelineShaderStageCreateInfo> stages_;
  std::vector<VkVertexInputBindingDescription> bindings_;
  std::vector<VkVertexInputAttributeDescription> attributes_;
  VkPrimitiveTopology topology_ = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  bool fixed_viewport_ = false;
  VkExtent2D extent_{0, 0};
  VkSampleCountFlagBits samples_ = VK_SAMPLE_COUNT_1_BIT;
  bool depth_test_ = false, depth_write_ = false, depth_clamp_ = false, discard_ = false, blend_ = false;
  VkCompareOp depth_op_ = VK_COMPARE_OP_NEVER;
  std::uint32_t colour_attachments_ = 1;
};

}  // namespace fluid::vk
