// swapchain.h - the viewer's window on the screen: the Vulkan device that presents to it (one
// VulkanContext, shared with the simulation and the height-map bake), the window's surface and
// swapchain, and the scene renderer's drawing (fluid/scene_draw.h) into its images.
#pragma once

#include "fluid/image.h"
#include "fluid/scene_draw.h"
#include "fluid/vulkan_context.h"

#include <memory>
#include <stdexcept>
#include <string>

struct GLFWwindow;

namespace fluid::view {

// Ends every "no device" error of the viewer.
extern const char* const kNoDeviceHint;

// No display, or a window system GLFW cannot use.
class NoDisplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The one device of a viewer session: a context whose instance has the window system's
// extensions and whose queue presents to the window, and the window's surface on it. Throws
// NoVulkanDeviceError (ending in kNoDeviceHint) when no device can present to the window.
struct WindowDevice {
  std::shared_ptr<VulkanContext> context;
  VkSurfaceKHR surface = VK_NULL_HANDLE;  // the Swapchain made from it destroys it
};
WindowDevice open_window_device(GLFWwindow* window, bool validation, int device_index);

// The swapchain of the window's surface with the scene's attachments, and the scene's drawing.
class Swapchain {
 public:
  Swapchain(GLFWwindow* window, const WindowDevice& device);
  ~Swapchain();
  Swapchain(const Swapchain&) = delete;
  Swapchain& operator=(const Swapchain&) = delete;

  std::string device_name() const;
  VkExtent2D extent() const;
  // Waits for the previous frame, so that its buffers can be rewritten.
  void wait_idle_frame();
  vk::SceneDraw& draw();
  // Draws a frame from the SceneDraw's current content; with `screenshot`, also reads the
  // picture back and returns it. Returns false (nothing drawn) while the window has no area.
  bool frame(Image* screenshot);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fluid::view
