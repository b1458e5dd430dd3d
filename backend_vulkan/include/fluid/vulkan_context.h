// vulkan_context.h - one Vulkan instance, physical device, VkDevice and queue, shared by everything
// that runs on that device: the simulation (VulkanBackend), the height-map bake
// (render_height_field_vulkan), the scene renderer (SceneRenderer) and the viewer's swapchain.
// Each of them takes a context in its options and makes its own only when given none, so a
// program that makes one context has one VkDevice, and buffers made by one part (the
// simulation's particles and surface mesh) can be used by another (the renderer) on the device.
//
// The device gets one queue from a family with graphics and compute (every Vulkan device with
// graphics has one), or compute alone where the device has no graphics; the optional features
// the parts use are enabled where offered: geometry shaders and transform feedback (the
// geometry-shader route to the surface), depth clamp (the height-map bake), full 32-bit draw
// indices (the renderer), and VK_KHR_swapchain when asked for. The parts submit to the one queue
// from the thread that made them and wait for their work before returning, so no part's work is
// in flight when another submits.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

struct VolkDeviceTable;

namespace fluid {

struct VulkanContextOptions {
  bool validation = false;  // VK_LAYER_KHRONOS_validation, its messages collected (validation_messages)
  // Also each validation message to this function as it arrives (a host's log), the last ones
  // while the context is destroyed (the validation layer's objects left undestroyed, which
  // validation_messages() can no longer be asked for).
  std::function<void(const std::string&)> message_sink;
  int device_index = -1;  // physical device; -1 picks discrete > integrated > virtual > CPU
  std::string app_name = "fluid";
  // Ends a "no device" error: what to do about it (empty: run on the CPU reference instead, or
  // install a driver).
  std::string no_device_hint;
  std::vector<const char*> instance_extensions;  // e.g. a window system's surface extensions
  bool swapchain = false;                        // enable VK_KHR_swapchain (an error where the device lacks it)
  // Called once with the instance, before a device is picked (e.g. to make a window's surface).
  std::function<void(VkInstance)> on_instance;
  // A further need of the queue family (e.g. presenting to that surface); the first family that
  // has graphics and compute and passes it is used.
  std::function<bool(VkPhysicalDevice, std::uint32_t family)> accept_queue;
};

// A device the host program made, for a context that adopts it (VulkanContext(const
// VulkanHostDevice&)): the simulation and the renderer then run on the host's VkDevice and queue,
// and the host draws from their buffers (Backend::surface_on_device) without a copy.
//
// What the host keeps: it owns the instance and the device and destroys them after every fluid
// object made on them (the context last). The context submits to `queue` from the thread that
// calls the simulation and waits for each submission before it returns, so the host must not
// submit to that queue from another thread meanwhile (Vulkan's external synchronisation of a
// VkQueue). Every object the library makes on the device is made and destroyed with
// `allocator`. The host's instance has its own layers (validation) and messenger: their messages
// go to the host, and validation_messages() stays empty.
struct VulkanHostDevice {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical_device = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  std::uint32_t queue_family = 0;  // must offer compute; graphics too for the renderer and the viewer
  std::uint32_t queue_index = 0;   // the queue of that family the library submits to
  // The loader entry the host uses (e.g. its own volk's or the system loader's
  // vkGetInstanceProcAddr); null: the system loader, libvulkan.so.1 / vulkan-1.dll.
  PFN_vkGetInstanceProcAddr get_instance_proc_addr = nullptr;
  const VkAllocationCallbacks* allocator = nullptr;  // null: the driver's allocator
  // The optional features the host enabled on the device (they cannot be queried from a
  // VkDevice): geometry shaders with VK_EXT_transform_feedback's transformFeedback (the
  // geometry-shader route to the surface), depthClamp (the height-map bake),
  // fullDrawIndexUint32 (the renderer's 32-bit indices). Left false, those parts say what is
  // missing.
  bool geometry_and_transform_feedback = false;
  bool depth_clamp = false;
  bool full_draw_index_uint32 = false;
};

class VulkanContext {
 public:
  // Throws NoVulkanDeviceError without a loader, a driver or a device (with a queue that
  // computes, and presents when asked), VulkanError when the validation layer is asked for and
  // missing or a call fails.
  explicit VulkanContext(const VulkanContextOptions& options = {});
  // Adopts the host's device (VulkanHostDevice); nothing is created or destroyed but the
  // library's own objects on it. Throws std::invalid_argument for a null handle, a queue family
  // or index the physical device does not have, or a family without compute; NoVulkanDeviceError
  // when no loader can be reached.
  explicit VulkanContext(const VulkanHostDevice& host);
  ~VulkanContext();
  VulkanContext(const VulkanContext&) = delete;
  VulkanContext& operator=(const VulkanContext&) = delete;

  VkInstance instance() const;
  VkPhysicalDevice physical_device() const;
  VkDevice device() const;
  VkQueue queue() const;
  std::uint32_t queue_family() const;
  // The allocation callbacks of every object made on the device (the host's when adopted; else null).
  const VkAllocationCallbacks* allocator() const;
  bool adopted() const;                  // made from a VulkanHostDevice: the device is the host's
  bool has_graphics() const;             // the queue also draws (the renderer, the bake and the viewer need it)
  std::uint32_t timestamp_bits() const;  // of the queue's family; 0: no timestamps
  const VkPhysicalDeviceProperties& properties() const;
  const VkPhysicalDeviceMemoryProperties& memory_properties() const;
  std::string device_name() const;
  // The optional features, as enabled on the device.
  bool geometry_route() const;                  // geometry shaders and transform feedback
  const std::string& geometry_missing() const;  // what of the two is missing, when not
  bool depth_clamp() const;
  bool full_draw_index_uint32() const;
  // The device's functions (volk), for the parts that call through a table (vulkan_helpers.h;
  // the struct is the library's renamed volk's, fluid/vulkan_volk.h).
  const VolkDeviceTable& functions() const;
  // Set when a submission timed out or the device was lost: waiting for idle could then block
  // for ever, so nothing waits any more.
  bool& lost();
  // Every message the validation layer sent since the context was made (empty without validation).
  std::vector<std::string> validation_messages() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The context a part runs on: `given`, or a new one of its own made with `validation` and
// `device_index` (what the part's options say), whose "no device" error ends in `hint` (null:
// the default).
std::shared_ptr<VulkanContext> context_or_new(std::shared_ptr<VulkanContext> given, bool validation, int device_index,
                                              const char* app_name, const char* hint = nullptr);

}  // namespace fluid
