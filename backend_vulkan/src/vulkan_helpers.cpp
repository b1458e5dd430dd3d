// vulkan_helpers.cpp - the command context, buffers, images and pipeline builder of
// vulkan_helpers.h, every call through the device's table.
#include "fluid/vulkan_helpers.h"

#include "fluid/vulkan_backend.h"
#include "fluid/vulkan_context.h"
#include "vk_check.h"
#include "vk_instance.h"

#include <algorithm>
#include <array>
#include <cstring>

namespace fluid::vk {

Device device_of(const VulkanContext& context) {
  Device c;
  c.physical = context.physical_device();
  c.device = context.device();
  c.d = &context.functions();
  c.alloc = context.allocator();
  c.props = context.properties();
  c.memory = context.memory_properties();
  c.full_draw_index_uint32 = context.full_draw_index_uint32();
  return c;
}

std::uint32_t memory_type(const VkPhysicalDeviceMemoryProperties& props, std::uint32_t bits,
                          VkMemoryPropertyFlags want) {
  for (std::uint32_t i = 0; i < props.memoryTypeCount; ++i)
    if ((bits & (1u << i)) && (props.memoryTypes[i].propertyFlags & want) == want) return i;
  throw VulkanError("no Vulkan memory type with the required properties");
}

VkDeviceMemory allocate(const Device& dev, const VkMemoryRequirements& req, VkMemoryPropertyFlags want,
                        const std::string& what) {
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  try {
    ai.memoryTypeIndex = memory_type(dev.memory, req.memoryTypeBits, want);
  } catch (const VulkanError&) {
    if (!(want & VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT)) throw;
    ai.memoryTypeIndex = memory_type(dev.memory, req.memoryTypeBits, want & ~VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  }
  VkDeviceMemory m = VK_NULL_HANDLE;
  const VkResult r = dev.d->vkAllocateMemory(dev.device, &ai, dev.alloc, &m);
  if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY)
    throw DeviceCapacityError(what + ": allocating " + std::to_string(req.size) + " bytes failed with " +
                              result_name(r));
  VK_CHECK(r);
  return m;
}

// ---- command context -----------------------------------------------------------------------------

CommandContext::CommandContext(const Device& dev, VkQueue queue, std::uint32_t queue_family, bool fence_signalled)
    : dev_(dev), queue_(queue) {
  try {
    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = queue_family;
    VK_CHECK(dev_.d->vkCreateCommandPool(dev_.device, &pci, dev_.alloc, &pool_));
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = pool_;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VK_CHECK(dev_.d->vkAllocateCommandBuffers(dev_.device, &ai, &cmd_));
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    if (fence_signalled) fci.flags = VK_FENCE_CREATE_SIGNALED_BIT;
    VK_CHECK(dev_.d->vkCreateFence(dev_.device, &fci, dev_.alloc, &fence_));
  } catch (...) {
    release();
    throw;
  }
}

CommandContext::~CommandContext() { release(); }

// The owner waits for the device first (the last submission must be finished).
void CommandContext::release() {
  if (!dev_.device) return;
  dev_.d->vkDestroyFence(dev_.device, fence_, dev_.alloc);
  dev_.d->vkDestroyCommandPool(dev_.device, pool_, dev_.alloc);  // frees the command buffer
  fence_ = VK_NULL_HANDLE;
  pool_ = VK_NULL_HANDLE;
  cmd_ = VK_NULL_HANDLE;
}

VkCommandBuffer CommandContext::begin() {
  VK_CHECK(dev_.d->vkResetCommandBuffer(cmd_, 0));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_CHECK(dev_.d->vkBeginCommandBuffer(cmd_, &bi));
  return cmd_;
}

void CommandContext::end() { VK_CHECK(dev_.d->vkEndCommandBuffer(cmd_)); }

void CommandContext::submit(VkSemaphore wait, VkPipelineStageFlags wait_stage, VkSemaphore signal) {
  VK_CHECK(dev_.d->vkResetFences(dev_.device, 1, &fence_));
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.waitSemaphoreCount = wait ? 1 : 0;
  si.pWaitSemaphores = wait ? &wait : nullptr;
  si.pWaitDstStageMask = wait ? &wait_stage : nullptr;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd_;
  si.signalSemaphoreCount = signal ? 1 : 0;
  si.pSignalSemaphores = signal ? &signal : nullptr;
  VK_CHECK(dev_.d->vkQueueSubmit(queue_, 1, &si, fence_));
}

void CommandContext::wait() { VK_CHECK(dev_.d->vkWaitForFences(dev_.device, 1, &fence_, VK_TRUE, UINT64_MAX)); }

void CommandContext::submit_and_wait(double timeout_s, const std::string& what, bool& lost) {
  vk::submit_and_wait({dev_.d->vkResetFences, dev_.d->vkQueueSubmit, dev_.d->vkWaitForFences}, dev_.device, queue_,
                      cmd_, fence_, timeout_s, what, dev_.props.deviceName, lost);
}

// ---- buffers and images --------------------------------------------------------------------------

Buffer create_buffer(const Device& dev, VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible,
                     const std::string& what) {
  Buffer b;
  b.size = std::max<VkDeviceSize>(size, 4);
  try {
    VkBufferCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    ci.size = b.size;
    ci.usage = usage;
    ci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VK_CHECK(dev.d->vkCreateBuffer(dev.device, &ci, dev.alloc, &b.buffer));
    VkMemoryRequirements req;
    dev.d->vkGetBufferMemoryRequirements(dev.device, b.buffer, &req);
    b.memory = allocate(dev, req,
                        host_visible ? (VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT)
                                     : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT,
                        what);
    VK_CHECK(dev.d->vkBindBufferMemory(dev.device, b.buffer, b.memory, 0));
    if (host_visible) VK_CHECK(dev.d->vkMapMemory(dev.device, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped));
  } catch (...) {
    destroy(dev, b);
    throw;
  }
  return b;
}

void destroy(const Device& dev, Buffer& b) {
  if (!dev.device) return;
  if (b.mapped) dev.d->vkUnmapMemory(dev.device, b.memory);
  dev.d->vkDestroyBuffer(dev.device, b.buffer, dev.alloc);
  dev.d->vkFreeMemory(dev.device, b.memory, dev.alloc);
  b = {};
}

// Host-visible and coherent: host writes before a submission are visible to it without a barrier.
void upload(const Device& dev, Buffer& b, VkBufferUsageFlags usage, const void* data, VkDeviceSize bytes,
            const std::string& what) {
  if (bytes == 0) return;
  if (bytes > b.size || !b.mapped) {
    destroy(dev, b);
    VkDeviceSize capacity = 4096;
    while (capacity < bytes) capacity *= 2;
    b = create_buffer(dev, capacity, usage, true, what);
  }
  std::memcpy(b.mapped, data, static_cast<std::size_t>(bytes));
}

void record_readback(const Device& dev, VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect,
                     VkExtent2D extent, VkBuffer buffer, VkImageLayout layout, VkPipelineStageFlags src_stages,
                     VkAccessFlags src_access) {
  const auto& d = *dev.d;
  const bool move = layout != VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  VkImageMemoryBarrier ib = layout_barrier(image, layout, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, src_access,
                                           VK_ACCESS_TRANSFER_READ_BIT, aspect);
  if (move) d.vkCmdPipelineBarrier(cmd, src_stages, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0, nullptr, 1, &ib);
  VkBufferImageCopy region{};
  region.imageSubresource = {aspect, 0, 0, 1};
  region.imageExtent = {extent.width, extent.height, 1};
  d.vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buffer, 1, &region);
  if (move) {
    ib = layout_barrier(image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, layout, VK_ACCESS_TRANSFER_READ_BIT, 0, aspect);
    d.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0, 0, nullptr, 0,
                           nullptr, 1, &ib);
  }
  VkBufferMemoryBarrier to_host{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
  to_host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  to_host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  to_host.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  to_host.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  to_host.buffer = buffer;
  to_host.size = VK_WHOLE_SIZE;
  d.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1, &to_host, 0,
                         nullptr);
}

void ImageResource::destroy(const Device& dev) {
  if (!dev.device) return;
  dev.d->vkDestroyImageView(dev.device, view, dev.alloc);
  dev.d->vkDestroyImage(dev.device, image, dev.alloc);
  dev.d->vkFreeMemory(dev.device, memory, dev.alloc);
  *this = {};
}

VkImageView create_view(const Device& dev, VkImage image, VkFormat format, VkImageAspectFlags aspect) {
  VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vci.image = image;
  vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vci.format = format;
  vci.subresourceRange = {aspect, 0, 1, 0, 1};
  VkImageView view = VK_NULL_HANDLE;
  VK_CHECK(dev.d->vkCreateImageView(dev.device, &vci, dev.alloc, &view));
  return view;
}

ImageResource create_image(const Device& dev, VkExtent2D extent, VkFormat format, VkImageUsageFlags usage,
                           VkSampleCountFlagBits samples, VkImageAspectFlags aspect, const std::string& what) {
  ImageResource out;
  try {
    VkImageCreateInfo ici{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    ici.imageType = VK_IMAGE_TYPE_2D;
    ici.format = format;
    ici.extent = {extent.width, extent.height, 1};
    ici.mipLevels = 1;
    ici.arrayLayers = 1;
    ici.samples = samples;
    ici.tiling = VK_IMAGE_TILING_OPTIMAL;
    ici.usage = usage;
    ici.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    ici.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    VK_CHECK(dev.d->vkCreateImage(dev.device, &ici, dev.alloc, &out.image));
    VkMemoryRequirements req;
    dev.d->vkGetImageMemoryRequirements(dev.device, out.image, &req);
    out.memory = allocate(dev, req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, what);
    VK_CHECK(dev.d->vkBindImageMemory(dev.device, out.image, out.memory, 0));
    out.view = create_view(dev, out.image, format, aspect);
  } catch (...) {
    out.destroy(dev);
    throw;
  }
  return out;
}

VkFramebuffer create_framebuffer(const Device& dev, VkRenderPass pass, std::span<const VkImageView> attachments,
                                 VkExtent2D extent) {
  VkFramebufferCreateInfo fci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  fci.renderPass = pass;
  fci.attachmentCount = static_cast<std::uint32_t>(attachments.size());
  fci.pAttachments = attachments.data();
  fci.width = extent.width;
  fci.height = extent.height;
  fci.layers = 1;
  VkFramebuffer fb = VK_NULL_HANDLE;
  VK_CHECK(dev.d->vkCreateFramebuffer(dev.device, &fci, dev.alloc, &fb));
  return fb;
}

VkSemaphore create_semaphore(const Device& dev) {
  VkSemaphoreCreateInfo sci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  VkSemaphore s = VK_NULL_HANDLE;
  VK_CHECK(dev.d->vkCreateSemaphore(dev.device, &sci, dev.alloc, &s));
  return s;
}

// ---- pipelines -----------------------------------------------------------------------------------

VkShaderModule create_shader_module(const Device& dev, std::span<const std::uint32_t> code) {
  VkShaderModuleCreateInfo mci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  mci.codeSize = code.size_bytes();
  mci.pCode = code.data();
  VkShaderModule module = VK_NULL_HANDLE;
  VK_CHECK(dev.d->vkCreateShaderModule(dev.device, &mci, dev.alloc, &module));
  return module;
}

VkAttachmentDescription cleared_attachment(VkFormat format, VkImageLayout final_layout, VkSampleCountFlagBits samples) {
  VkAttachmentDescription a{};
  a.format = format;
  a.samples = samples;
  a.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  a.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  a.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  a.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  a.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  a.finalLayout = final_layout;
  return a;
}

VkRenderPass create_render_pass(const Device& dev, std::span<const VkAttachmentDescription> attachments,
                                const VkSubpassDescription& subpass,
                                std::span<const VkSubpassDependency> dependencies) {
  VkRenderPassCreateInfo ci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  ci.attachmentCount = static_cast<std::uint32_t>(attachments.size());
  ci.pAttachments = attachments.data();
  ci.subpassCount = 1;
  ci.pSubpasses = &subpass;
  ci.dependencyCount = static_cast<std::uint32_t>(dependencies.size());
  ci.pDependencies = dependencies.empty() ? nullptr : dependencies.data();
  VkRenderPass pass = VK_NULL_HANDLE;
  VK_CHECK(dev.d->vkCreateRenderPass(dev.device, &ci, dev.alloc, &pass));
  return pass;
}

VkPipelineLayout create_pipeline_layout(const Device& dev, std::span<const VkPushConstantRange> push_constants,
                                        std::span<const VkDescriptorSetLayout> set_layouts) {
  VkPipelineLayoutCreateInfo lci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  lci.setLayoutCount = static_cast<std::uint32_t>(set_layouts.size());
  lci.pSetLayouts = set_layouts.empty() ? nullptr : set_layouts.data();
  lci.pushConstantRangeCount = static_cast<std::uint32_t>(push_constants.size());
  lci.pPushConstantRanges = push_constants.empty() ? nullptr : push_constants.data();
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VK_CHECK(dev.d->vkCreatePipelineLayout(dev.device, &lci, dev.alloc, &layout));
  return layout;
}

PipelineBuilder& PipelineBuilder::stage(VkShaderStageFlagBits stage, VkShaderModule module) {
  VkPipelineShaderStageCreateInfo s{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  s.stage = stage;
  s.module = module;
  s.pName = "main";
  stages_.push_back(s);
  return *this;
}

PipelineBuilder& PipelineBuilder::vertex_input(std::span<const VkVertexInputBindingDescription> bindings,
                                               std::span<const VkVertexInputAttributeDescription> attributes) {
  bindings_.assign(bindings.begin(), bindings.end());
  attributes_.assign(attributes.begin(), attributes.end());
  return *this;
}

PipelineBuilder& PipelineBuilder::topology(VkPrimitiveTopology t) {
  topology_ = t;
  return *this;
}

PipelineBuilder& PipelineBuilder::viewport(VkExtent2D extent) {
  fixed_viewport_ = true;
  extent_ = extent;
  return *this;
}

PipelineBuilder& PipelineBuilder::samples(VkSampleCountFlagBits s) {
  samples_ = s;
  return *this;
}

PipelineBuilder& PipelineBuilder::depth(bool test, bool write, VkCompareOp op) {
  depth_test_ = test;
  depth_write_ = write;
  depth_op_ = op;
  return *this;
}

PipelineBuilder& PipelineBuilder::depth_clamp(bool on) {
  depth_clamp_ = on;
  return *this;
}

PipelineBuilder& PipelineBuilder::rasterizer_discard(bool on) {
  discard_ = on;
  return *this;
}

PipelineBuilder& PipelineBuilder::alpha_blend(bool on) {
  blend_ = on;
  return *this;
}

PipelineBuilder& PipelineBuilder::colour_attachments(std::uint32_t n) {
  colour_attachments_ = n;
  return *this;
}

VkPipeline PipelineBuilder::build(const Device& dev, VkPipelineLayout layout, VkRenderPass pass,
                                  std::uint32_t subpass) const {
  VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  vi.vertexBindingDescriptionCount = static_cast<std::uint32_t>(bindings_.size());
  vi.pVertexBindingDescriptions = bindings_.data();
  vi.vertexAttributeDescriptionCount = static_cast<std::uint32_t>(attributes_.size());
  vi.pVertexAttributeDescriptions = attributes_.data();
  VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  ia.topology = topology_;
  const VkViewport viewport{0.0f, 0.0f, static_cast<float>(extent_.width), static_cast<float>(extent_.height),
                            0.0f, 1.0f};
  const VkRect2D scissor{{0, 0}, extent_};
  VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  vp.viewportCount = 1;
  vp.pViewports = fixed_viewport_ ? &viewport : nullptr;
  vp.scissorCount = 1;
  vp.pScissors = fixed_viewport_ ? &scissor : nullptr;
  // Otherwise viewport and scissor follow the target (a swapchain is resized).
  const std::array<VkDynamicState, 2> dynamic{VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dyn{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
  dyn.dynamicStateCount = static_cast<std::uint32_t>(dynamic.size());
  dyn.pDynamicStates = dynamic.data();
  VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  rs.depthClampEnable = depth_clamp_ ? VK_TRUE : VK_FALSE;
  rs.rasterizerDiscardEnable = discard_ ? VK_TRUE : VK_FALSE;
  rs.polygonMode = VK_POLYGON_MODE_FILL;
  rs.cullMode = VK_CULL_MODE_NONE;
  rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  rs.lineWidth = 1.0f;
  VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  ms.rasterizationSamples = samples_;
  VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  ds.depthTestEnable = depth_test_ ? VK_TRUE : VK_FALSE;
  ds.depthWriteEnable = depth_write_ ? VK_TRUE : VK_FALSE;
  ds.depthCompareOp = depth_op_;
  VkPipelineColorBlendAttachmentState cba{};
  cba.colorWriteMask =
      VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  if (blend_) {
    cba.blendEnable = VK_TRUE;
    cba.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
    cba.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    cba.colorBlendOp = VK_BLEND_OP_ADD;
    cba.srcAlphaBlendFactor = VK_BLEND_FACTOR_ZERO;
    cba.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;  // the picture stays opaque
    cba.alphaBlendOp = VK_BLEND_OP_ADD;
  }
  VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  cb.attachmentCount = colour_attachments_ > 0 ? 1 : 0;
  cb.pAttachments = colour_attachments_ > 0 ? &cba : nullptr;

  VkGraphicsPipelineCreateInfo gci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  gci.stageCount = static_cast<std::uint32_t>(stages_.size());
  gci.pStages = stages_.data();
  gci.pVertexInputState = &vi;
  gci.pInputAssemblyState = &ia;
  gci.pViewportState = &vp;
  gci.pRasterizationState = &rs;
  gci.pMultisampleState = &ms;
  gci.pDepthStencilState = &ds;
  gci.pColorBlendState = &cb;
  gci.pDynamicState = fixed_viewport_ ? nullptr : &dyn;
  gci.layout = layout;
  gci.renderPass = pass;
  gci.subpass = subpass;
  VkPipeline pipeline = VK_NULL_HANDLE;
  VK_CHECK(dev.d->vkCreateGraphicsPipelines(dev.device, VK_NULL_HANDLE, 1, &gci, dev.alloc, &pipeline));
  return pipeline;
}

}  // namespace fluid::vk
