// swapchain.cpp - the viewer's window device and swapchain (swapchain.h).
#include "swapchain.h"

#include "fluid/vulkan_backend.h"
#include "fluid/vulkan_helpers.h"
#include "fluid/vulkan_volk.h"
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cstring>
#include <vector>

namespace fluid::view {

const char* const kNoDeviceHint =
    "; the viewer needs a Vulkan device that can present to a window: install a Vulkan driver (on Debian, the "
    "package mesa-vulkan-drivers provides lavapipe, a software Vulkan device)";

WindowDevice open_window_device(GLFWwindow* window, bool validation, int device_index) {
  std::uint32_t n = 0;
  const char** names = glfwGetRequiredInstanceExtensions(&n);
  if (!names) throw NoVulkanDeviceError(std::string("GLFW finds no Vulkan window-system support") + kNoDeviceHint);
  WindowDevice out;
  VulkanContextOptions o;
  o.validation = validation;
  o.device_index = device_index;
  o.app_name = "fluidview";
  o.no_device_hint = kNoDeviceHint;
  o.instance_extensions.assign(names, names + n);
  o.swapchain = true;
  PFN_vkGetPhysicalDeviceSurfaceSupportKHR support = nullptr;
  o.on_instance = [&](VkInstance instance) {
    support = reinterpret_cast<PFN_vkGetPhysicalDeviceSurfaceSupportKHR>(
        vkGetInstanceProcAddr(instance, "vkGetPhysicalDeviceSurfaceSupportKHR"));
    if (!support)
      throw NoVulkanDeviceError(std::string("the Vulkan loader has no vkGetPhysicalDeviceSurfaceSupportKHR") +
                                kNoDeviceHint);
    FLUID_VK_CHECK(glfwCreateWindowSurface(instance, window, nullptr, &out.surface));
  };
  o.accept_queue = [&](VkPhysicalDevice p, std::uint32_t family) {
    VkBool32 ok = VK_FALSE;
    FLUID_VK_CHECK(support(p, family, out.surface, &ok));
    return ok == VK_TRUE;
  };
  out.context = std::make_shared<VulkanContext>(o);
  return out;
}

struct Swapchain::Impl {
 public:
  Impl(GLFWwindow* window, std::shared_ptr<VulkanContext> context, VkSurfaceKHR surface)
      : window_(window), context_(std::move(context)), surface_(surface) {
    try {
      init();
    } catch (...) {
      destroy();  // whatever was made
      throw;
    }
  }

  ~Impl() { destroy(); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  std::string device_name() const { return ctx_.props.deviceName; }
  VkExtent2D extent() const { return extent_; }

  // Waits for the previous frame, so that its buffers can be rewritten.
  void wait_idle_frame() { commands_->wait(); }
  vk::SceneDraw& draw() { return *draw_; }

  // Draws a frame from the SceneDraw's current content; with `screenshot`, also reads the
  // picture back and returns it. Returns false (nothing drawn) while the window has no area.
  bool frame(Image* screenshot) {
    if (extent_.width == 0 || extent_.height == 0 || stale_) {
      recreate_swapchain();
      if (extent_.width == 0 || extent_.height == 0) return false;
    }
    std::uint32_t index = 0;
    VkResult r = ctx_.d->vkAcquireNextImageKHR(device_, swapchain_, UINT64_MAX, acquired_, VK_NULL_HANDLE, &index);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) {
      stale_ = true;
      return false;
    }
    if (r != VK_SUBOPTIMAL_KHR) FLUID_VK_CHECK(r);

    const VkCommandBuffer cmd = commands_->begin();
    vk::record_device_data_barrier(ctx_, cmd);  // the simulation's buffers, when drawn from
    draw_->record_shadow(cmd);
    VkRenderPassBeginInfo rbi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rbi.renderPass = pass_;
    rbi.framebuffer = targets_->framebuffer(index);
    rbi.renderArea = {{0, 0}, extent_};
    rbi.clearValueCount = targets_->clear_value_count();
    rbi.pClearValues = targets_->clear_values();
    ctx_.d->vkCmdBeginRenderPass(cmd, &rbi, VK_SUBPASS_CONTENTS_INLINE);
    draw_->record(cmd, extent_);
    ctx_.d->vkCmdEndRenderPass(cmd);
    // After the pass the image is PRESENT_SRC; it goes to TRANSFER_SRC for the copy and back.
    if (screenshot)
      vk::record_readback(ctx_, cmd, images_[index], VK_IMAGE_ASPECT_COLOR_BIT, extent_, readback_.buffer,
                          VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                          VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
    commands_->end();
    commands_->submit(acquired_, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, rendered_[index]);

    VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    pi.waitSemaphoreCount = 1;
    pi.pWaitSemaphores = &rendered_[index];
    pi.swapchainCount = 1;
    pi.pSwapchains = &swapchain_;
    pi.pImageIndices = &index;
    r = ctx_.d->vkQueuePresentKHR(queue_, &pi);
    if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) stale_ = true;
    else FLUID_VK_CHECK(r);

    if (screenshot) {
      wait_idle_frame();
      screenshot->width = extent_.width;
      screenshot->height = extent_.height;
      screenshot->rgba.resize(std::size_t{4} * extent_.width * extent_.height);
      std::memcpy(screenshot->rgba.data(), readback_.mapped, screenshot->rgba.size());
      const bool bgra = format_ == VK_FORMAT_B8G8R8A8_UNORM;
      for (std::size_t p = 0; p < screenshot->rgba.size(); p += 4) {
        if (bgra) std::swap(screenshot->rgba[p], screenshot->rgba[p + 2]);
        screenshot->rgba[p + 3] = 255;
      }
    }
    return true;
  }

 private:
  void init() {
    // The surface functions of the context's instance, held here (volk's global instance
    // functions may be another instance's).
    const VkInstance instance = context_->instance();
    const auto load = [&](const char* name) {
      const PFN_vkVoidFunction f = vkGetInstanceProcAddr(instance, name);
      if (!f) throw NoVulkanDeviceError(std::string("the Vulkan loader has no ") + name + kNoDeviceHint);
      return f;
    };
    surface_fn_.capabilities = reinterpret_cast<PFN_vkGetPhysicalDeviceSurfaceCapabilitiesKHR>(
        load("vkGetPhysicalDeviceSurfaceCapabilitiesKHR"));
    surface_fn_.formats =
        reinterpret_cast<PFN_vkGetPhysicalDeviceSurfaceFormatsKHR>(load("vkGetPhysicalDeviceSurfaceFormatsKHR"));
    surface_fn_.destroy = reinterpret_cast<PFN_vkDestroySurfaceKHR>(load("vkDestroySurfaceKHR"));
    device_ = context_->device();
    queue_ = context_->queue();
    ctx_ = vk::device_of(*context_);
    commands_ = std::make_unique<vk::CommandContext>(ctx_, queue_, context_->queue_family(), true);
    acquired_ = vk::create_semaphore(ctx_);

    format_ = pick_format();
    samples_ = vk::scene_samples(ctx_.props);
    pass_ = vk::create_scene_render_pass(ctx_, format_, samples_, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR);
    draw_ = std::make_unique<vk::SceneDraw>(ctx_, pass_, samples_);
    create_swapchain();
  }

  // Idempotent: what init() made, in reverse order.
  void destroy() {
    if (device_) {
      ctx_.d->vkDeviceWaitIdle(device_);
      draw_.reset();
      destroy_swapchain();
      ctx_.d->vkDestroyRenderPass(device_, pass_, nullptr);
      vk::destroy(ctx_, readback_);
      ctx_.d->vkDestroySemaphore(device_, acquired_, nullptr);
      commands_.reset();
    }
    if (surface_ && surface_fn_.destroy) surface_fn_.destroy(context_->instance(), surface_, nullptr);
    device_ = VK_NULL_HANDLE;
    surface_ = VK_NULL_HANDLE;
  }

  VkFormat pick_format() const {
    std::uint32_t n = 0;
    FLUID_VK_CHECK(surface_fn_.formats(ctx_.physical, surface_, &n, nullptr));
    std::vector<VkSurfaceFormatKHR> formats(n);
    FLUID_VK_CHECK(surface_fn_.formats(ctx_.physical, surface_, &n, formats.data()));
    // UNORM: the shaders encode their output for display themselves, as for the offscreen picture.
    for (VkFormat want : {VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM})
      for (const VkSurfaceFormatKHR& f : formats)
        if (f.format == want && f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) return want;
    throw VulkanError("the window's surface offers neither B8G8R8A8_UNORM nor R8G8B8A8_UNORM on " + ctx_.label());
  }

  void create_swapchain() {
    VkSurfaceCapabilitiesKHR caps;
    FLUID_VK_CHECK(surface_fn_.capabilities(ctx_.physical, surface_, &caps));
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(window_, &fw, &fh);
    extent_ =
        caps.currentExtent.width != 0xFFFFFFFFu
            ? caps.currentExtent
            : VkExtent2D{
                  std::clamp(static_cast<std::uint32_t>(fw), caps.minImageExtent.width, caps.maxImageExtent.width),
                  std::clamp(static_cast<std::uint32_t>(fh), caps.minImageExtent.height, caps.maxImageExtent.height)};
    stale_ = false;
    if (extent_.width == 0 || extent_.height == 0) return;  // minimised: no swapchain until it has an area
    if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT))
      throw VulkanError("the window's swapchain images cannot be copied from on " + ctx_.label() +
                        " (no VK_IMAGE_USAGE_TRANSFER_SRC_BIT): no screenshots");
    VkSwapchainCreateInfoKHR sci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    sci.surface = surface_;
    sci.minImageCount =
        caps.maxImageCount ? std::min(caps.minImageCount + 1, caps.maxImageCount) : caps.minImageCount + 1;
    sci.imageFormat = format_;
    sci.imageColorSpace = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
    sci.imageExtent = extent_;
    sci.imageArrayLayers = 1;
    sci.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    sci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    sci.preTransform = caps.currentTransform;
    sci.compositeAlpha =
        (caps.supportedCompositeAlpha & VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR)
            ? VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR
            : static_cast<VkCompositeAlphaFlagBitsKHR>(caps.supportedCompositeAlpha & -caps.supportedCompositeAlpha);
    sci.presentMode = VK_PRESENT_MODE_FIFO_KHR;  // always offered
    sci.clipped = VK_TRUE;
    FLUID_VK_CHECK(ctx_.d->vkCreateSwapchainKHR(device_, &sci, nullptr, &swapchain_));
    std::uint32_t n = 0;
    FLUID_VK_CHECK(ctx_.d->vkGetSwapchainImagesKHR(device_, swapchain_, &n, nullptr));
    images_.resize(n);
    FLUID_VK_CHECK(ctx_.d->vkGetSwapchainImagesKHR(device_, swapchain_, &n, images_.data()));
    for (VkImage image : images_) {
      views_.push_back(vk::create_view(ctx_, image, format_, VK_IMAGE_ASPECT_COLOR_BIT));
      // One per image: a present may still wait on it when the next frame signals another.
      rendered_.push_back(vk::create_semaphore(ctx_));
    }
    targets_ = std::make_unique<vk::SceneTargets>(ctx_, pass_, format_, samples_, extent_, views_);

    // The screenshot's readback, sized for this swapchain.
    vk::destroy(ctx_, readback_);
    readback_ = vk::create_buffer(ctx_, VkDeviceSize{4} * extent_.width * extent_.height,
                                  VK_BUFFER_USAGE_TRANSFER_DST_BIT, true, "the screenshot's readback");
  }

  void destroy_swapchain() {
    targets_.reset();
    for (VkImageView v : views_) ctx_.d->vkDestroyImageView(device_, v, nullptr);
    for (VkSemaphore s : rendered_) ctx_.d->vkDestroySemaphore(device_, s, nullptr);
    views_.clear();
    rendered_.clear();
    images_.clear();
    ctx_.d->vkDestroySwapchainKHR(device_, swapchain_, nullptr);
    swapchain_ = VK_NULL_HANDLE;
  }

  void recreate_swapchain() {
    FLUID_VK_CHECK(ctx_.d->vkDeviceWaitIdle(device_));
    destroy_swapchain();
    create_swapchain();
  }

  GLFWwindow* window_;
  std::shared_ptr<VulkanContext> context_;  // first: it outlives everything made on it
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  struct {
    PFN_vkGetPhysicalDeviceSurfaceCapabilitiesKHR capabilities = nullptr;
    PFN_vkGetPhysicalDeviceSurfaceFormatsKHR formats = nullptr;
    PFN_vkDestroySurfaceKHR destroy = nullptr;
  } surface_fn_;
  VkDevice device_ = VK_NULL_HANDLE;
  vk::Device ctx_;  // calls through the context's table
  VkQueue queue_ = VK_NULL_HANDLE;
  std::unique_ptr<vk::CommandContext> commands_;
  VkSemaphore acquired_ = VK_NULL_HANDLE;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  VkSampleCountFlagBits samples_ = VK_SAMPLE_COUNT_1_BIT;
  VkRenderPass pass_ = VK_NULL_HANDLE;
  std::unique_ptr<vk::SceneDraw> draw_;
  VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
  VkExtent2D extent_{0, 0};
  bool stale_ = false;
  std::vector<VkImage> images_;
  std::vector<VkImageView> views_;
  std::vector<VkSemaphore> rendered_;
  std::unique_ptr<vk::SceneTargets> targets_;
  vk::Buffer readback_;  // the screenshot's
};

Swapchain::Swapchain(GLFWwindow* window, const WindowDevice& device)
    : impl_(std::make_unique<Impl>(window, device.context, device.surface)) {}
Swapchain::~Swapchain() = default;
std::string Swapchain::device_name() const { return impl_->device_name(); }
VkExtent2D Swapchain::extent() const { return impl_->extent(); }
void Swapchain::wait_idle_frame() { impl_->wait_idle_frame(); }
vk::SceneDraw& Swapchain::draw() { return impl_->draw(); }
bool Swapchain::frame(Image* screenshot) { return impl_->frame(screenshot); }

}  // namespace fluid::view
