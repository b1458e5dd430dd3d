// scene_render.cpp - SceneRenderer: the scene drawn offscreen (scene_draw.cpp) and read back.
//
// Its own instance and device with one graphics queue, like the height-map render: it runs
// beside any simulation backend. One picture image (RGBA8 UNORM, resolved from 4x MSAA where
// offered), one depth image, one host-visible readback buffer, one command buffer reused per
// picture with a fence wait, so the vertex buffers are never rewritten while in use.
#include "fluid/scene_render.h"

#include "scene_draw.h"
#include "vk_check.h"
#include "vk_instance.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace fluid {

namespace {

constexpr VkFormat kPictureFormat = VK_FORMAT_R8G8B8A8_UNORM;

}  // namespace

const char* const kPictureNoDeviceHint =
    "; pictures need a Vulkan device even with --backend cpu: install a Vulkan driver (on Debian, the package "
    "mesa-vulkan-drivers provides lavapipe, a software Vulkan device), or leave out --render";

RenderInput scene_render_input(const Scene& scene, const HeightField* terrain, const SurfaceMesh* surface,
                               const std::vector<Particle>* particles) {
  RenderInput in;
  in.domain = scene.domain;
  in.terrain = terrain;
  in.surface = surface;
  in.particles = particles;
  in.camera = scene_camera(scene);
  in.show_terrain = scene.render.terrain;
  in.show_surface = scene.render.surface;
  in.show_particles = scene.render.particles;
  in.particle_radius = 0.5 * scene.fluid.spacing;
  const double fall = std::sqrt(2.0 * glm::length(scene.gravity) * (scene.domain.max.y - scene.domain.min.y));
  in.speed_max = fall > 0.0 ? fall : 1.0;
  return in;
}

struct SceneRenderer::Impl {
  VulkanOptions options;
  std::uint32_t width = 0, height = 0;
  // The device (options.context, or one of its own), declared first so that it outlives what is
  // made on it.
  std::shared_ptr<VulkanContext> context;
  VkPhysicalDeviceProperties props{};
  std::uint32_t queue_family = 0;
  VkDevice device = VK_NULL_HANDLE;
  const VkAllocationCallbacks* alloc = nullptr;  // the context's
  VolkDeviceTable d{};
  vk::DeviceContext ctx;
  VkQueue queue = VK_NULL_HANDLE;
  VkCommandPool pool = VK_NULL_HANDLE;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
  vk::ImageResource picture;
  VkRenderPass pass = VK_NULL_HANDLE;
  std::unique_ptr<vk::SceneTargets> targets;
  std::unique_ptr<vk::SceneDraw> draw;
  VkBuffer readback = VK_NULL_HANDLE;
  VkDeviceMemory readback_memory = VK_NULL_HANDLE;
  void* readback_mapped = nullptr;
  double last_ms = 0.0;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  ~Impl() {
    if (device) {
      if (!context->lost()) d.vkDeviceWaitIdle(device);  // after a timeout it could block for ever
      draw.reset();
      targets.reset();
      picture.destroy(ctx);
      d.vkDestroyRenderPass(device, pass, alloc);
      d.vkDestroyBuffer(device, readback, alloc);
      d.vkFreeMemory(device, readback_memory, alloc);
      d.vkDestroyFence(device, fence, alloc);
      d.vkDestroyCommandPool(device, pool, alloc);
    }
  }

  void init() {
    context = context_or_new(options.context, options.validation, options.device_index, "fluid scene render",
                             kPictureNoDeviceHint);
    const VkPhysicalDevice physical = context->physical_device();
    props = context->properties();
    queue_family = context->queue_family();
    const std::string label = "the device '" + std::string(props.deviceName) + "'";
    if (!context->has_graphics())
      throw NoVulkanDeviceError(label + " has no graphics queue to draw with" + kPictureNoDeviceHint);
    const std::uint32_t dim =
        std::min({props.limits.maxImageDimension2D, props.limits.maxFramebufferWidth, props.limits.maxFramebufferHeight,
                  props.limits.maxViewportDimensions[0], props.limits.maxViewportDimensions[1]});
    if (width > dim || height > dim)
      throw DeviceCapacityError("a picture of " + std::to_string(width) + " x " + std::to_string(height) +
                                " pixels is too large for " + label + ", which renders at most " + std::to_string(dim) +
                                " x " + std::to_string(dim));
    VkFormatProperties fp;
    vkGetPhysicalDeviceFormatProperties(physical, vk::kSceneDepthFormat, &fp);
    if (!(fp.optimalTilingFeatures & VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT))
      throw VulkanError(label + " cannot render to a VK_FORMAT_D32_SFLOAT depth image");
    vkGetPhysicalDeviceFormatProperties(physical, kPictureFormat, &fp);
    const VkFormatFeatureFlags need = VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT | VK_FORMAT_FEATURE_TRANSFER_SRC_BIT;
    if ((fp.optimalTilingFeatures & need) != need)
      throw VulkanError(label + " cannot render to and copy from a VK_FORMAT_R8G8B8A8_UNORM image");

    device = context->device();
    alloc = context->allocator();
    d = context->functions();
    queue = context->queue();
    ctx = vk::device_context(*context, &d);

    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = queue_family;
    VK_CHECK(d.vkCreateCommandPool(device, &pci, alloc, &pool));
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = pool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VK_CHECK(d.vkAllocateCommandBuffers(device, &ai, &cmd));
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VK_CHECK(d.vkCreateFence(device, &fci, alloc, &fence));

    samples = vk::scene_samples(props);
    const VkExtent2D extent{width, height};
    picture = vk::create_image(ctx, extent, kPictureFormat,
                               VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                               VK_SAMPLE_COUNT_1_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
    pass = vk::create_scene_render_pass(ctx, kPictureFormat, samples, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
    targets = std::make_unique<vk::SceneTargets>(ctx, pass, kPictureFormat, samples, extent,
                                                 std::span<const VkImageView>(&picture.view, 1));
    draw = std::make_unique<vk::SceneDraw>(ctx, pass, samples);

    VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bci.size = VkDeviceSize{4} * width * height;
    bci.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VK_CHECK(d.vkCreateBuffer(device, &bci, alloc, &readback));
    VkMemoryRequirements req;
    d.vkGetBufferMemoryRequirements(device, readback, &req);
    VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    mai.allocationSize = req.size;
    mai.memoryTypeIndex = vk::memory_type(ctx.memory, req.memoryTypeBits,
                                          VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    const VkResult r = d.vkAllocateMemory(device, &mai, alloc, &readback_memory);
    if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY)
      throw DeviceCapacityError("the picture's readback of " + std::to_string(req.size) + " bytes does not fit " +
                                label + " (" + vk::result_name(r) + ")");
    VK_CHECK(r);
    VK_CHECK(d.vkBindBufferMemory(device, readback, readback_memory, 0));
    VK_CHECK(d.vkMapMemory(device, readback_memory, 0, VK_WHOLE_SIZE, 0, &readback_mapped));
  }

  void record() {
    VK_CHECK(d.vkResetCommandBuffer(cmd, 0));
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(d.vkBeginCommandBuffer(cmd, &bi));
    vk::record_device_data_barrier(ctx, cmd);  // the simulation's buffers, when drawn from
    VkRenderPassBeginInfo rbi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rbi.renderPass = pass;
    rbi.framebuffer = targets->framebuffer(0);
    rbi.renderArea = {{0, 0}, {width, height}};
    rbi.clearValueCount = targets->clear_value_count();
    rbi.pClearValues = targets->clear_values();
    d.vkCmdBeginRenderPass(cmd, &rbi, VK_SUBPASS_CONTENTS_INLINE);
    draw->record(cmd, {width, height});
    d.vkCmdEndRenderPass(cmd);  // the picture is now TRANSFER_SRC_OPTIMAL (the pass's dependency)

    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {width, height, 1};
    d.vkCmdCopyImageToBuffer(cmd, picture.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback, 1, &region);
    VkBufferMemoryBarrier to_host{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
    to_host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    to_host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    to_host.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    to_host.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    to_host.buffer = readback;
    to_host.size = VK_WHOLE_SIZE;
    d.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1, &to_host,
                           0, nullptr);
    VK_CHECK(d.vkEndCommandBuffer(cmd));
  }

  // Host writes to coherent memory before the submission are visible to it without a barrier.
  void submit_and_wait() {
    vk::submit_and_wait({d.vkResetFences, d.vkQueueSubmit, d.vkWaitForFences}, device, queue, cmd, fence,
                        options.timeout_s, "the picture", props.deviceName, context->lost());
  }
};

SceneRenderer::SceneRenderer(std::uint32_t width, std::uint32_t height, const VulkanOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (width == 0 || height == 0) throw std::invalid_argument("a picture needs at least 1 x 1 pixels");
  impl_->options = options;
  impl_->width = width;
  impl_->height = height;
  impl_->init();  // on a throw, ~Impl releases whatever was made
}

SceneRenderer::~SceneRenderer() = default;

Image SceneRenderer::render(const RenderInput& input) {
  Impl& m = *impl_;
  if (m.context->lost())
    throw VulkanError("the picture's device was lost or timed out earlier; make a new SceneRenderer");
  const auto t0 = std::chrono::steady_clock::now();
  m.draw->update(input);
  m.record();
  m.submit_and_wait();
  Image img;
  img.width = m.width;
  img.height = m.height;
  img.rgba.resize(std::size_t{4} * m.width * m.height);
  std::memcpy(img.rgba.data(), m.readback_mapped, img.rgba.size());
  m.last_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return img;
}

std::uint32_t SceneRenderer::width() const { return impl_->width; }
std::uint32_t SceneRenderer::height() const { return impl_->height; }
std::uint32_t SceneRenderer::samples() const { return static_cast<std::uint32_t>(impl_->samples); }
std::string SceneRenderer::device_name() const { return impl_->props.deviceName; }
double SceneRenderer::last_render_ms() const { return impl_->last_ms; }
std::vector<std::string> SceneRenderer::validation_messages() const { return impl_->context->validation_messages(); }

}  // namespace fluid
