// fluidview - the simulation in a window: the scene renderer's drawing (scene_draw.h) into a
// GLFW window's Vulkan swapchain while a backend steps, with the per-pass times on screen.
//
//   fluidview SCENE [--backend cpu|vulkan|vulkan-hlsl|d3d11] [--frames N [--screenshot FILE]] [--validation] [--device I]
//
// Left drag orbits, right drag pans, the wheel zooms; Space pauses, N steps once (paused), R
// resets, S / P / T toggle the surface, the particles and the terrain, Esc quits. With --frames
// it runs N frames (one step each) and exits; with --screenshot too, the last frame is written
// as a PNG. Exit codes as fluidsim's: 0 done, 1 invalid scene, 3 no display or no usable Vulkan
// device, 4 any other failure.
#include "fluid/camera.h"
#include "fluid/emitters.h"
#include "fluid/image.h"
#include "fluid/plan.h"
#include "fluid/policy.h"
#include "fluid/scene.h"
#include "fluid/scene_render.h"
#include "fluid/simulation.h"
#include "fluid/vulkan_backend.h"
#include "scene_draw.h"
#include "vk_check.h"
#include "vk_instance.h"

#include <volk.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <stb_easy_font.h>

#include <CLI/CLI.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace fluid {
namespace {

constexpr const char* kNoDeviceHint =
    "; the viewer needs a Vulkan device that can present to a window: install a Vulkan driver (on Debian, the "
    "package mesa-vulkan-drivers provides lavapipe, a software Vulkan device)";

// No display, or a window system GLFW cannot use.
class NoDisplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string glfw_error;
void on_glfw_error(int, const char* description) { glfw_error = description ? description : "unknown GLFW error"; }

// Orbit camera around a target: yaw about +y, pitch above the horizon, distance.
struct Orbit {
  glm::dvec3 target{0.0};
  double yaw = 0.0, pitch = 0.0, distance = 1.0, fov_deg = 45.0;

  static Orbit from(const Camera& c) {
    Orbit o;
    o.target = c.target;
    const glm::dvec3 off = c.position - c.target;
    o.distance = glm::length(off);
    o.yaw = std::atan2(off.x, off.z);
    o.pitch = std::asin(std::clamp(off.y / o.distance, -1.0, 1.0));
    o.fov_deg = c.fov_deg;
    return o;
  }
  Camera camera() const {
    const glm::dvec3 dir(std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw));
    return {target + distance * dir, target, fov_deg};
  }
};

// Input state, written by the GLFW callbacks.
struct Controls {
  Orbit orbit;
  bool paused = false, step_once = false, reset = false, quit = false;
  bool show_surface = true, show_particles = false, show_terrain = true;
  bool orbiting = false, panning = false;
  double last_x = 0.0, last_y = 0.0;
};

void on_key(GLFWwindow* w, int key, int, int action, int) {
  if (action != GLFW_PRESS) return;
  auto* c = static_cast<Controls*>(glfwGetWindowUserPointer(w));
  switch (key) {
    case GLFW_KEY_SPACE: c->paused = !c->paused; break;
    case GLFW_KEY_N: c->step_once = c->paused; break;
    case GLFW_KEY_R: c->reset = true; break;
    case GLFW_KEY_S: c->show_surface = !c->show_surface; break;
    case GLFW_KEY_P: c->show_particles = !c->show_particles; break;
    case GLFW_KEY_T: c->show_terrain = !c->show_terrain; break;
    case GLFW_KEY_ESCAPE: c->quit = true; break;
    default: break;
  }
}

void on_button(GLFWwindow* w, int button, int action, int) {
  auto* c = static_cast<Controls*>(glfwGetWindowUserPointer(w));
  glfwGetCursorPos(w, &c->last_x, &c->last_y);
  if (button == GLFW_MOUSE_BUTTON_LEFT) c->orbiting = action == GLFW_PRESS;
  if (button == GLFW_MOUSE_BUTTON_RIGHT) c->panning = action == GLFW_PRESS;
}

void on_cursor(GLFWwindow* w, double x, double y) {
  auto* c = static_cast<Controls*>(glfwGetWindowUserPointer(w));
  const double dx = x - c->last_x, dy = y - c->last_y;
  c->last_x = x, c->last_y = y;
  Orbit& o = c->orbit;
  if (c->orbiting) {
    o.yaw -= 0.008 * dx;
    o.pitch = std::clamp(o.pitch + 0.008 * dy, -1.5, 1.5);
  } else if (c->panning) {
    const Camera cam = o.camera();
    const glm::dvec3 forward = glm::normalize(cam.target - cam.position);
    const glm::dvec3 right = glm::normalize(glm::cross(forward, glm::dvec3(0.0, 1.0, 0.0)));
    const glm::dvec3 up = glm::cross(right, forward);
    o.target += 0.0015 * o.distance * (-dx * right + dy * up);
  }
}

void on_scroll(GLFWwindow* w, double, double dy) {
  auto* c = static_cast<Controls*>(glfwGetWindowUserPointer(w));
  c->orbit.distance *= std::pow(0.9, dy);
}

// Text as overlay triangles: stb_easy_font's quads, scaled, over a translucent panel. A tab in a
// line starts its second column, which lines up after the widest first column. Returns the
// panel's height.
constexpr float kLineHeight = 10.0f;  // stb_easy_font's, unscaled

float add_text(std::vector<vk::OverlayVertex>& out, float x, float y, float scale, const std::vector<std::string>& lines) {
  const auto width_of = [](const std::string& text) {
    return static_cast<float>(stb_easy_font_width(const_cast<char*>(text.c_str())));
  };
  const auto quad = [&](float x0, float y0, float x1, float y1, std::uint32_t rgba) {
    const vk::OverlayVertex a{x0, y0, rgba}, b{x1, y0, rgba}, c{x1, y1, rgba}, d{x0, y1, rgba};
    out.insert(out.end(), {a, b, c, a, c, d});
  };
  struct StbVertex {
    float x, y, z;
    unsigned char c[4];
  };
  std::vector<StbVertex> buffer(4 * 1000);
  unsigned char white[4] = {240, 240, 240, 255};
  const auto print = [&](float px, float py, const std::string& text) {
    const int quads = stb_easy_font_print(0.0f, 0.0f, const_cast<char*>(text.c_str()), white, buffer.data(),
                                          static_cast<int>(buffer.size() * sizeof(StbVertex)));
    for (int q = 0; q < quads; ++q) {
      const StbVertex* v = &buffer[static_cast<std::size_t>(4 * q)];
      quad(px + scale * v[0].x, py + scale * v[0].y, px + scale * v[2].x, py + scale * v[2].y, 0xFFF0F0F0u);
    }
  };
  float column = 0.0f;  // unscaled pixels
  for (const std::string& l : lines)
    if (const std::size_t tab = l.find('\t'); tab != std::string::npos)
      column = std::max(column, width_of(l.substr(0, tab)) + 12.0f);
  float width = 0.0f;
  for (const std::string& l : lines) {
    const std::size_t tab = l.find('\t');
    width = std::max(width, tab == std::string::npos ? width_of(l) : column + width_of(l.substr(tab + 1)));
  }
  const float height = scale * kLineHeight * static_cast<float>(lines.size()) + 10.0f;
  quad(x - 6.0f, y - 6.0f, x + scale * width + 6.0f, y + height - 6.0f, 0x90201810u);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const float py = y + scale * kLineHeight * static_cast<float>(i);
    const std::size_t tab = lines[i].find('\t');
    print(x, py, lines[i].substr(0, tab));
    if (tab != std::string::npos) print(x + scale * column, py, lines[i].substr(tab + 1));
  }
  return height;
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// The window, the device that presents to it, and the swapchain with the scene's attachments.
class Viewer {
 public:
  Viewer(GLFWwindow* window, bool validation, int device_index) : window_(window) {
    try {
      init(validation, device_index);
    } catch (...) {
      destroy();  // whatever was made
      throw;
    }
  }

  ~Viewer() { destroy(); }
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;

  std::string device_name() const { return ctx_.props.deviceName; }
  VkExtent2D extent() const { return extent_; }

  // Waits for the previous frame, so that its buffers can be rewritten.
  void wait_idle_frame() {
    VK_CHECK(d_.vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX));
  }
  vk::SceneDraw& draw() { return *draw_; }

  // Draws a frame from the SceneDraw's current content; with `screenshot`, also reads the
  // picture back and returns it. Returns false (nothing drawn) while the window has no area.
  bool frame(Image* screenshot) {
    if (extent_.width == 0 || extent_.height == 0 || stale_) {
      recreate_swapchain();
      if (extent_.width == 0 || extent_.height == 0) return false;
    }
    std::uint32_t index = 0;
    VkResult r = d_.vkAcquireNextImageKHR(device_, swapchain_, UINT64_MAX, acquired_, VK_NULL_HANDLE, &index);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) {
      stale_ = true;
      return false;
    }
    if (r != VK_SUBOPTIMAL_KHR) VK_CHECK(r);
    VK_CHECK(d_.vkResetFences(device_, 1, &fence_));

    VK_CHECK(d_.vkResetCommandBuffer(cmd_, 0));
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(d_.vkBeginCommandBuffer(cmd_, &bi));
    VkRenderPassBeginInfo rbi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rbi.renderPass = pass_;
    rbi.framebuffer = targets_->framebuffer(index);
    rbi.renderArea = {{0, 0}, extent_};
    rbi.clearValueCount = targets_->clear_value_count();
    rbi.pClearValues = targets_->clear_values();
    d_.vkCmdBeginRenderPass(cmd_, &rbi, VK_SUBPASS_CONTENTS_INLINE);
    draw_->record(cmd_, extent_);
    d_.vkCmdEndRenderPass(cmd_);
    if (screenshot) record_copy(images_[index]);
    VK_CHECK(d_.vkEndCommandBuffer(cmd_));

    const VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.waitSemaphoreCount = 1;
    si.pWaitSemaphores = &acquired_;
    si.pWaitDstStageMask = &wait_stage;
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd_;
    si.signalSemaphoreCount = 1;
    si.pSignalSemaphores = &rendered_[index];
    VK_CHECK(d_.vkQueueSubmit(queue_, 1, &si, fence_));

    VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    pi.waitSemaphoreCount = 1;
    pi.pWaitSemaphores = &rendered_[index];
    pi.swapchainCount = 1;
    pi.pSwapchains = &swapchain_;
    pi.pImageIndices = &index;
    r = d_.vkQueuePresentKHR(queue_, &pi);
    if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR)
      stale_ = true;
    else
      VK_CHECK(r);

    if (screenshot) {
      wait_idle_frame();
      screenshot->width = extent_.width;
      screenshot->height = extent_.height;
      screenshot->rgba.resize(std::size_t{4} * extent_.width * extent_.height);
      std::memcpy(screenshot->rgba.data(), readback_mapped_, screenshot->rgba.size());
      const bool bgra = format_ == VK_FORMAT_B8G8R8A8_UNORM;
      for (std::size_t p = 0; p < screenshot->rgba.size(); p += 4) {
        if (bgra) std::swap(screenshot->rgba[p], screenshot->rgba[p + 2]);
        screenshot->rgba[p + 3] = 255;
      }
    }
    return true;
  }

 private:
  void init(bool validation, int device_index) {
    std::uint32_t n = 0;
    const char** names = glfwGetRequiredInstanceExtensions(&n);
    if (!names) throw NoVulkanDeviceError("GLFW finds no Vulkan window-system support: " + glfw_error + kNoDeviceHint);
    const std::vector<const char*> extensions(names, names + n);
    instance_ = vk::create_instance("fluidview", validation, &log_, kNoDeviceHint, extensions);
    // The surface functions of this instance, held here: volk's global instance functions are
    // reloaded for the simulation backend's instance, which has no surface extension.
    const auto load = [&](const char* name) {
      const PFN_vkVoidFunction f = vkGetInstanceProcAddr(instance_.instance, name);
      if (!f) throw NoVulkanDeviceError(std::string("the Vulkan loader has no ") + name + kNoDeviceHint);
      return f;
    };
    surface_fn_.support = reinterpret_cast<PFN_vkGetPhysicalDeviceSurfaceSupportKHR>(load("vkGetPhysicalDeviceSurfaceSupportKHR"));
    surface_fn_.capabilities = reinterpret_cast<PFN_vkGetPhysicalDeviceSurfaceCapabilitiesKHR>(
        load("vkGetPhysicalDeviceSurfaceCapabilitiesKHR"));
    surface_fn_.formats = reinterpret_cast<PFN_vkGetPhysicalDeviceSurfaceFormatsKHR>(load("vkGetPhysicalDeviceSurfaceFormatsKHR"));
    surface_fn_.destroy = reinterpret_cast<PFN_vkDestroySurfaceKHR>(load("vkDestroySurfaceKHR"));
    VK_CHECK(glfwCreateWindowSurface(instance_.instance, window_, nullptr, &surface_));
    const VkSurfaceKHR surface = surface_;
    const vk::PickedDevice picked = vk::pick_device(
        instance_.instance, device_index, VK_QUEUE_GRAPHICS_BIT, "graphics queue that can present to the window; it",
        kNoDeviceHint, [this, surface](VkPhysicalDevice p, std::uint32_t family) {
          VkBool32 ok = VK_FALSE;
          VK_CHECK(surface_fn_.support(p, family, surface, &ok));
          return ok == VK_TRUE;
        });
    family_ = picked.queue_family;
    VkPhysicalDeviceFeatures features{};
    vkGetPhysicalDeviceFeatures(picked.physical, &features);
    const float priority = 1.0f;
    VkDeviceQueueCreateInfo q{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    q.queueFamilyIndex = family_;
    q.queueCount = 1;
    q.pQueuePriorities = &priority;
    VkPhysicalDeviceFeatures enabled{};
    enabled.fullDrawIndexUint32 = features.fullDrawIndexUint32;
    const char* device_extensions[] = {VK_KHR_SWAPCHAIN_EXTENSION_NAME};
    VkDeviceCreateInfo ci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    ci.queueCreateInfoCount = 1;
    ci.pQueueCreateInfos = &q;
    ci.enabledExtensionCount = 1;
    ci.ppEnabledExtensionNames = device_extensions;
    ci.pEnabledFeatures = &enabled;
    VK_CHECK(vkCreateDevice(picked.physical, &ci, nullptr, &device_));
    volkLoadDeviceTable(&d_, device_);
    d_.vkGetDeviceQueue(device_, family_, 0, &queue_);
    ctx_.physical = picked.physical;
    ctx_.device = device_;
    ctx_.d = &d_;
    ctx_.props = picked.props;
    vkGetPhysicalDeviceMemoryProperties(picked.physical, &ctx_.memory);
    ctx_.full_draw_index_uint32 = features.fullDrawIndexUint32 == VK_TRUE;

    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = family_;
    VK_CHECK(d_.vkCreateCommandPool(device_, &pci, nullptr, &pool_));
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = pool_;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VK_CHECK(d_.vkAllocateCommandBuffers(device_, &ai, &cmd_));
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    fci.flags = VK_FENCE_CREATE_SIGNALED_BIT;
    VK_CHECK(d_.vkCreateFence(device_, &fci, nullptr, &fence_));
    VkSemaphoreCreateInfo sci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VK_CHECK(d_.vkCreateSemaphore(device_, &sci, nullptr, &acquired_));

    format_ = pick_format();
    samples_ = vk::scene_samples(ctx_.props);
    pass_ = vk::create_scene_render_pass(ctx_, format_, samples_, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR);
    draw_ = std::make_unique<vk::SceneDraw>(ctx_, pass_, samples_);
    create_swapchain();
  }

  // Idempotent: what init() made, in reverse order.
  void destroy() {
    if (device_) {
      d_.vkDeviceWaitIdle(device_);
      draw_.reset();
      destroy_swapchain();
      d_.vkDestroyRenderPass(device_, pass_, nullptr);
      d_.vkDestroyBuffer(device_, readback_, nullptr);
      d_.vkFreeMemory(device_, readback_memory_, nullptr);
      d_.vkDestroySemaphore(device_, acquired_, nullptr);
      d_.vkDestroyFence(device_, fence_, nullptr);
      d_.vkDestroyCommandPool(device_, pool_, nullptr);
      d_.vkDestroyDevice(device_, nullptr);
    }
    if (surface_) surface_fn_.destroy(instance_.instance, surface_, nullptr);
    instance_.destroy();
    device_ = VK_NULL_HANDLE;
    surface_ = VK_NULL_HANDLE;
  }

  VkFormat pick_format() const {
    std::uint32_t n = 0;
    VK_CHECK(surface_fn_.formats(ctx_.physical, surface_, &n, nullptr));
    std::vector<VkSurfaceFormatKHR> formats(n);
    VK_CHECK(surface_fn_.formats(ctx_.physical, surface_, &n, formats.data()));
    // UNORM: the shaders encode their output for display themselves, as for the offscreen picture.
    for (VkFormat want : {VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM})
      for (const VkSurfaceFormatKHR& f : formats)
        if (f.format == want && f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) return want;
    throw VulkanError("the window's surface offers neither B8G8R8A8_UNORM nor R8G8B8A8_UNORM on " + ctx_.label());
  }

  void create_swapchain() {
    VkSurfaceCapabilitiesKHR caps;
    VK_CHECK(surface_fn_.capabilities(ctx_.physical, surface_, &caps));
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(window_, &fw, &fh);
    extent_ = caps.currentExtent.width != 0xFFFFFFFFu
                  ? caps.currentExtent
                  : VkExtent2D{std::clamp(static_cast<std::uint32_t>(fw), caps.minImageExtent.width, caps.maxImageExtent.width),
                               std::clamp(static_cast<std::uint32_t>(fh), caps.minImageExtent.height, caps.maxImageExtent.height)};
    stale_ = false;
    if (extent_.width == 0 || extent_.height == 0) return;  // minimised: no swapchain until it has an area
    if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT))
      throw VulkanError("the window's swapchain images cannot be copied from on " + ctx_.label() +
                        " (no VK_IMAGE_USAGE_TRANSFER_SRC_BIT): no screenshots");
    VkSwapchainCreateInfoKHR sci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    sci.surface = surface_;
    sci.minImageCount = caps.maxImageCount ? std::min(caps.minImageCount + 1, caps.maxImageCount) : caps.minImageCount + 1;
    sci.imageFormat = format_;
    sci.imageColorSpace = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
    sci.imageExtent = extent_;
    sci.imageArrayLayers = 1;
    sci.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    sci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    sci.preTransform = caps.currentTransform;
    sci.compositeAlpha = (caps.supportedCompositeAlpha & VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR)
                             ? VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR
                             : static_cast<VkCompositeAlphaFlagBitsKHR>(caps.supportedCompositeAlpha & -caps.supportedCompositeAlpha);
    sci.presentMode = VK_PRESENT_MODE_FIFO_KHR;  // always offered
    sci.clipped = VK_TRUE;
    VK_CHECK(d_.vkCreateSwapchainKHR(device_, &sci, nullptr, &swapchain_));
    std::uint32_t n = 0;
    VK_CHECK(d_.vkGetSwapchainImagesKHR(device_, swapchain_, &n, nullptr));
    images_.resize(n);
    VK_CHECK(d_.vkGetSwapchainImagesKHR(device_, swapchain_, &n, images_.data()));
    for (VkImage image : images_) {
      VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
      vci.image = image;
      vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
      vci.format = format_;
      vci.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
      VkImageView view = VK_NULL_HANDLE;
      VK_CHECK(d_.vkCreateImageView(device_, &vci, nullptr, &view));
      views_.push_back(view);
      // One per image: a present may still wait on it when the next frame signals another.
      VkSemaphoreCreateInfo semci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
      VkSemaphore s = VK_NULL_HANDLE;
      VK_CHECK(d_.vkCreateSemaphore(device_, &semci, nullptr, &s));
      rendered_.push_back(s);
    }
    targets_ = std::make_unique<vk::SceneTargets>(ctx_, pass_, format_, samples_, extent_, views_);

    // The screenshot's readback, sized for this swapchain.
    d_.vkDestroyBuffer(device_, readback_, nullptr);
    d_.vkFreeMemory(device_, readback_memory_, nullptr);
    readback_ = VK_NULL_HANDLE;
    readback_memory_ = VK_NULL_HANDLE;
    VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bci.size = VkDeviceSize{4} * extent_.width * extent_.height;
    bci.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VK_CHECK(d_.vkCreateBuffer(device_, &bci, nullptr, &readback_));
    VkMemoryRequirements req;
    d_.vkGetBufferMemoryRequirements(device_, readback_, &req);
    VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    mai.allocationSize = req.size;
    mai.memoryTypeIndex = vk::memory_type(ctx_.memory, req.memoryTypeBits,
                                          VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    VK_CHECK(d_.vkAllocateMemory(device_, &mai, nullptr, &readback_memory_));
    VK_CHECK(d_.vkBindBufferMemory(device_, readback_, readback_memory_, 0));
    VK_CHECK(d_.vkMapMemory(device_, readback_memory_, 0, VK_WHOLE_SIZE, 0, &readback_mapped_));
  }

  void destroy_swapchain() {
    targets_.reset();
    for (VkImageView v : views_) d_.vkDestroyImageView(device_, v, nullptr);
    for (VkSemaphore s : rendered_) d_.vkDestroySemaphore(device_, s, nullptr);
    views_.clear();
    rendered_.clear();
    images_.clear();
    d_.vkDestroySwapchainKHR(device_, swapchain_, nullptr);
    swapchain_ = VK_NULL_HANDLE;
  }

  void recreate_swapchain() {
    VK_CHECK(d_.vkDeviceWaitIdle(device_));
    destroy_swapchain();
    create_swapchain();
  }

  // After the pass the image is PRESENT_SRC; it goes to TRANSFER_SRC for the copy and back.
  void record_copy(VkImage image) {
    VkImageMemoryBarrier b = vk::layout_barrier(image, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                                VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    d_.vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0,
                            nullptr, 0, nullptr, 1, &b);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {extent_.width, extent_.height, 1};
    d_.vkCmdCopyImageToBuffer(cmd_, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback_, 1, &region);
    b.srcAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    b.dstAccessMask = 0;
    b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    b.newLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    d_.vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0, 0, nullptr,
                            0, nullptr, 1, &b);
    VkBufferMemoryBarrier h{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
    h.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    h.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    h.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    h.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    h.buffer = readback_;
    h.size = VK_WHOLE_SIZE;
    d_.vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1, &h, 0,
                            nullptr);
  }

  GLFWwindow* window_;
  vk::MessageLog log_;  // before instance_: its messenger writes here until destroyed
  vk::Instance instance_;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  struct {
    PFN_vkGetPhysicalDeviceSurfaceSupportKHR support = nullptr;
    PFN_vkGetPhysicalDeviceSurfaceCapabilitiesKHR capabilities = nullptr;
    PFN_vkGetPhysicalDeviceSurfaceFormatsKHR formats = nullptr;
    PFN_vkDestroySurfaceKHR destroy = nullptr;
  } surface_fn_;
  std::uint32_t family_ = 0;
  VkDevice device_ = VK_NULL_HANDLE;
  VolkDeviceTable d_{};
  vk::DeviceContext ctx_;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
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
  VkBuffer readback_ = VK_NULL_HANDLE;
  VkDeviceMemory readback_memory_ = VK_NULL_HANDLE;
  void* readback_mapped_ = nullptr;
};

struct Options {
  std::string scene, backend = "vulkan", screenshot;
  std::optional<std::uint64_t> frames;
  bool validation = false;
  int device = -1;
};

struct GlfwSession {
  GlfwSession() {
    glfwSetErrorCallback(on_glfw_error);
    if (!glfwInit())
      throw NoDisplayError("cannot open a window: " + glfw_error +
                           " (is DISPLAY set? without a screen, run under xvfb-run for a virtual one)");
  }
  ~GlfwSession() { glfwTerminate(); }
};

int view(const Options& opt) {
  const Scene scene = load_scene(opt.scene);
  SimulationOptions so;
  so.backend = opt.backend;
  so.backend_options = {opt.validation, opt.device};
  so.surface = true;  // S toggles the surface at any time: its passes are always there
  check_backend_name(so.backend);
  HeightField terrain = bake_terrain(scene, so.backend_options);  // before the window, as a bad map stops it

  GlfwSession glfw;
  if (!glfwVulkanSupported()) throw NoVulkanDeviceError("GLFW finds no Vulkan loader" + std::string(kNoDeviceHint));
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  const std::string title = "fluidview - " + scene.name;
  GLFWwindow* window = glfwCreateWindow(static_cast<int>(scene.render.width), static_cast<int>(scene.render.height),
                                        title.c_str(), nullptr, nullptr);
  if (!window) throw NoDisplayError("cannot open a window: " + glfw_error);
  struct WindowGuard {
    GLFWwindow* w;
    ~WindowGuard() { glfwDestroyWindow(w); }
  } window_guard{window};

  Viewer viewer(window, opt.validation, opt.device);
  // After the viewer: volk's global functions then belong to the backend's instance.
  Simulation sim(scene, so, std::move(terrain));
  const Plan& plan = sim.plan();
  Backend* const backend = &sim.backend();

  Controls controls;
  controls.orbit = Orbit::from(scene_camera(scene));
  controls.show_surface = scene.render.surface;
  controls.show_particles = scene.render.particles;
  controls.show_terrain = scene.render.terrain;
  glfwSetWindowUserPointer(window, &controls);
  glfwSetKeyCallback(window, on_key);
  glfwSetMouseButtonCallback(window, on_button);
  glfwSetCursorPosCallback(window, on_cursor);
  glfwSetScrollCallback(window, on_scroll);

  // The run as fluidsim starts it: seeded particles, then the emitters' due ones.
  const auto n_seeded = static_cast<std::uint32_t>(seed_particles(scene).size());
  std::optional<EmitterSchedule> emitters;
  double t = 0.0;
  std::uint64_t steps = 0;
  std::string status;
  const auto reset = [&] {
    backend->set_state(initial_state(seed_particles(scene)));
    emitters.emplace(scene, n_seeded);
    backend->emit(emitters->due(0.0));
    backend->reset_timings();
    t = 0.0;
    steps = 0;
    status.clear();
  };
  reset();

  const RenderInput base = scene_render_input(scene, &plan.terrain, nullptr, nullptr);
  const double speed_limit = 10.0 * base.speed_max;
  double fps = 0.0, frame_ms = 0.0;
  auto last = std::chrono::steady_clock::now();
  std::uint64_t frame = 0;
  std::optional<Image> shot;
  while (!glfwWindowShouldClose(window) && !controls.quit) {
    const bool last_frame = opt.frames && frame + 1 >= *opt.frames;
    glfwPollEvents();
    if (controls.reset) {
      controls.reset = false;
      reset();
    }
    const bool automatic = opt.frames.has_value();  // --frames: every frame steps, whatever the keys
    if ((automatic || !controls.paused || controls.step_once) && status.empty()) {
      controls.step_once = false;
      if (steps > 0) backend->emit(emitters->due(t));
      const StepScalars s = backend->step();
      ++steps;
      if (!std::isfinite(s.dt) || s.dt <= 0.0 || !std::isfinite(s.max_speed) || s.max_speed > speed_limit) {
        status = "stopped: the simulation blew up at step " + std::to_string(steps) + " (max speed " +
                 fixed(s.max_speed, 2) + " m/s); R resets";
        controls.paused = true;
      }
      t += scene.time.dt.value_or(s.dt);
    }

    const Snapshot snap = backend->snapshot();
    std::optional<SurfaceMesh> mesh;
    if (controls.show_surface) mesh = backend->extract_surface();
    RenderInput in = base;
    in.camera = controls.orbit.camera();
    in.surface = mesh ? &*mesh : nullptr;
    in.particles = &snap.particles;
    in.show_surface = controls.show_surface;
    in.show_particles = controls.show_particles;
    in.show_terrain = controls.show_terrain;

    std::vector<std::string> lines;
    lines.push_back(scene.name + "   t = " + fixed(t, 4) + " s   step " + std::to_string(steps) + "   " +
                    std::to_string(snap.particles.size()) + " particles   " +
                    (status.empty() ? (controls.paused && !automatic ? "paused" : "running") : status));
    lines.push_back(fixed(fps, 1) + " FPS (" + fixed(frame_ms, 0) + " ms a frame)   " + backend->name() + " on " +
                    backend->device_name() + ", drawn on " + viewer.device_name());
    lines.push_back("drag: orbit  right drag: pan  wheel: zoom  Space: pause  N: step  R: reset");
    lines.push_back("S: surface " + std::string(controls.show_surface ? "on" : "off") + "  P: particles " +
                    (controls.show_particles ? "on" : "off") + "  T: terrain " + (controls.show_terrain ? "on" : "off") +
                    "  Esc: quit");
    std::vector<vk::OverlayVertex> overlay;
    const float scale = 1.25f;
    add_text(overlay, 12.0f, 12.0f, scale, lines);
    // The passes' mean milliseconds per run, in the bottom-left corner.
    std::vector<std::string> passes{"pass\tms (mean)"};
    for (const PassTiming& p : backend->pass_timings()) passes.push_back(p.name + "\t" + fixed(p.mean_ms(), 3));
    const float passes_height = scale * kLineHeight * static_cast<float>(passes.size()) + 10.0f;
    add_text(overlay, 12.0f, static_cast<float>(viewer.extent().height) - passes_height - 6.0f, scale, passes);

    viewer.wait_idle_frame();
    viewer.draw().update(in);
    viewer.draw().set_overlay(overlay, viewer.extent());
    const bool want_shot = last_frame && !opt.screenshot.empty();
    if (want_shot) shot.emplace();
    if (!viewer.frame(want_shot ? &*shot : nullptr)) {
      if (want_shot) shot.reset();
      glfwWaitEventsTimeout(0.05);
      if (!automatic) continue;
    }

    const auto now = std::chrono::steady_clock::now();
    frame_ms = std::chrono::duration<double, std::milli>(now - last).count();
    last = now;
    fps = frame_ms > 0.0 ? 0.8 * fps + 0.2 * 1000.0 / frame_ms : fps;
    ++frame;
    if (opt.frames && frame >= *opt.frames) break;
  }
  viewer.wait_idle_frame();
  if (!opt.screenshot.empty()) {
    if (!shot) throw std::runtime_error("no frame was drawn, so there is no screenshot (was the window minimised?)");
    write_png(opt.screenshot, *shot);
    std::printf("fluidview: %s: %llu frames, %llu steps, t = %.4f s; screenshot %ux%u written to %s\n",
                scene.name.c_str(), static_cast<unsigned long long>(frame), static_cast<unsigned long long>(steps), t,
                shot->width, shot->height, opt.screenshot.c_str());
  }
  return 0;
}

}  // namespace
}  // namespace fluid

int main(int argc, char** argv) {
  CLI::App app{"fluidview: the SPH liquid in a window (Vulkan)"};
  fluid::Options opt;
  app.add_option("scene", opt.scene, "scene file (JSON)")->required();
  app.add_option("--backend", opt.backend, "simulation backend: cpu (the double-precision reference), vulkan, vulkan-hlsl, or d3d11 where built (Windows; drawn with Vulkan either way)")
      ->check(CLI::IsMember(fluid::backend_names()));
  auto* frames = app.add_option("--frames", opt.frames, "run this many frames (one step each), then exit")
                     ->check(CLI::PositiveNumber);
  app.add_option("--screenshot", opt.screenshot, "write the last frame to this PNG file (needs --frames)")
      ->needs(frames);
  app.add_flag("--validation", opt.validation, "enable the Khronos validation layer");
  app.add_option("--device", opt.device, "Vulkan physical device index (default: the best)");
  CLI11_PARSE(app, argc, argv);
  try {
    return fluid::view(opt);
  } catch (const fluid::SceneError& e) {
    std::fprintf(stderr, "fluidview: invalid scene: %s\n", e.what());
    return 1;
  } catch (const fluid::NoDisplayError& e) {
    std::fprintf(stderr, "fluidview: %s\n", e.what());
    return 3;
  } catch (const fluid::NoVulkanDeviceError& e) {
    std::fprintf(stderr, "fluidview: %s\n", e.what());
    return 3;
  } catch (const fluid::DeviceCapacityError& e) {
    std::fprintf(stderr, "fluidview: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fluidview: %s\n", e.what());
    return 4;
  }
}
