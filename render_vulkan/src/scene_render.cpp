// scene_render.cpp - SceneRenderer: the scene drawn offscreen (scene_draw.cpp) and read back.
//
// Its own instance and device with one graphics queue, like the height-map render: it runs
// beside any simulation backend. One picture image (RGBA8 UNORM, resolved from 4x MSAA where
// offered), one depth image, one host-visible readback buffer, one command buffer reused per
// picture with a fence wait, so the vertex buffers are never rewritten while in use.
#include "fluid/scene_render.h"

#include "fluid/scene_draw.h"
#include "fluid/vulkan_volk.h"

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
    "; pictures need a Vulkan device, also of a run on the CPU reference: install a Vulkan driver (on Debian, the "
    "package mesa-vulkan-drivers provides lavapipe, a software Vulkan device), or draw none";

RenderInput scene_render_input(const Scene& scene, const HeightField* terrain, const SurfaceMesh* surface,
                               const std::vector<Particle>* particles) {
  RenderInput in;
  in.domain = scene.domain;
  in.terrain = terrain;
  in.surface = surface;
  in.particles = particles;
  in.camera = scene_camera(scene);
  in.light = camera_light(in.camera);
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
  vk::Device dev;
  std::unique_ptr<vk::CommandContext> commands;
  VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
  vk::ImageResource picture;
  VkRenderPass pass = VK_NULL_HANDLE;
  std::unique_ptr<vk::SceneTargets> targets;
  std::unique_ptr<vk::SceneDraw> draw;
  vk::Buffer readback;
  double last_ms = 0.0;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  ~Impl() {
    if (dev.device) {
      if (!context->lost()) dev.d->vkDeviceWaitIdle(dev.device);  // after a timeout it could block for ever
      draw.reset();
      targets.reset();
      picture.destroy(dev);
      dev.d->vkDestroyRenderPass(dev.device, pass, dev.alloc);
      vk::destroy(dev, readback);
      commands.reset();
    }
  }

  void init() {
    context = context_or_new(options.context, options.validation, options.device_index, "fluid scene render",
                             kPictureNoDeviceHint);
    const VkPhysicalDevice physical = context->physical_device();
    props = context->properties();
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

    dev = vk::device_of(*context);
    commands = std::make_unique<vk::CommandContext>(dev, context->queue(), context->queue_family());
    samples = vk::scene_samples(props);
    const VkExtent2D extent{width, height};
    picture = vk::create_image(
        dev, extent, kPictureFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
        VK_SAMPLE_COUNT_1_BIT, VK_IMAGE_ASPECT_COLOR_BIT, "the picture's image does not fit " + label);
    pass = vk::create_scene_render_pass(dev, kPictureFormat, samples, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
    targets = std::make_unique<vk::SceneTargets>(dev, pass, kPictureFormat, samples, extent,
                                                 std::span<const VkImageView>(&picture.view, 1));
    draw = std::make_unique<vk::SceneDraw>(dev, pass, samples);
    readback = vk::create_buffer(dev, VkDeviceSize{4} * width * height, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true,
                                 "the picture's readback does not fit " + label);
  }

  void record() {
    const VkCommandBuffer cmd = commands->begin();
    vk::record_device_data_barrier(dev, cmd);  // the simulation's buffers, when drawn from
    draw->record_shadow(cmd);
    VkRenderPassBeginInfo rbi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rbi.renderPass = pass;
    rbi.framebuffer = targets->framebuffer(0);
    rbi.renderArea = {{0, 0}, {width, height}};
    rbi.clearValueCount = targets->clear_value_count();
    rbi.pClearValues = targets->clear_values();
    dev.d->vkCmdBeginRenderPass(cmd, &rbi, VK_SUBPASS_CONTENTS_INLINE);
    draw->record(cmd, {width, height});
    dev.d->vkCmdEndRenderPass(cmd);  // the picture is now TRANSFER_SRC_OPTIMAL (the pass's dependency)
    vk::record_readback(dev, cmd, picture.image, VK_IMAGE_ASPECT_COLOR_BIT, {width, height}, readback.buffer);
    commands->end();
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
  // Host writes to coherent memory before the submission are visible to it without a barrier.
  m.commands->submit_and_wait(m.options.timeout_s, "the picture", m.context->lost());
  Image img;
  img.width = m.width;
  img.height = m.height;
  img.rgba.resize(std::size_t{4} * m.width * m.height);
  std::memcpy(img.rgba.data(), m.readback.mapped, img.rgba.size());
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
