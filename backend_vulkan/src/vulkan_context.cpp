// vulkan_context.cpp - the one instance and device of a program's Vulkan work (vulkan_context.h).
#include "fluid/vulkan_context.h"

#include "fluid/vulkan_backend.h"
#include "vk_check.h"
#include "vk_instance.h"

#include "fluid/vulkan_volk.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace fluid {

struct VulkanContext::Impl {
  vk::MessageLog log;  // before `vkinst`: its messenger writes here until destroyed
  vk::Instance vkinst;
  vk::PickedDevice picked;
  VkPhysicalDeviceMemoryProperties memory{};
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  VolkDeviceTable table{};
  bool graphics = false, geometry = false, depth_clamp = false, full_index = false, lost = false;
  bool adopted = false;                          // the host's device: not ours to destroy
  const VkAllocationCallbacks* alloc = nullptr;  // the host's allocator when adopted
  std::string geometry_missing;

  explicit Impl(const VulkanContextOptions& o) {
    try {
      init(o);
    } catch (...) {
      release();
      throw;
    }
  }
  explicit Impl(const VulkanHostDevice& h) { adopt(h); }
  ~Impl() { release(); }

  void release() {
    if (adopted) return;  // the host destroys its own device and instance
    if (device) {
      if (!lost) vkDeviceWaitIdle(device);
      vkDestroyDevice(device, nullptr);
      device = VK_NULL_HANDLE;
    }
    vkinst.destroy();
  }

  static bool has_extension(VkPhysicalDevice physical, const char* name) {
    std::uint32_t n = 0;
    VK_CHECK(vkEnumerateDeviceExtensionProperties(physical, nullptr, &n, nullptr));
    std::vector<VkExtensionProperties> exts(n);
    VK_CHECK(vkEnumerateDeviceExtensionProperties(physical, nullptr, &n, exts.data()));
    return std::any_of(exts.begin(), exts.end(),
                       [&](const VkExtensionProperties& e) { return std::strcmp(e.extensionName, name) == 0; });
  }

  void adopt(const VulkanHostDevice& h) {
    if (!h.instance || !h.physical_device || !h.device)
      throw std::invalid_argument("VulkanHostDevice: instance, physical_device and device must all be set");
    adopted = true;
    alloc = h.allocator;
    const VkResult loaded =
        h.get_instance_proc_addr ? (volkInitializeCustom(h.get_instance_proc_addr), VK_SUCCESS) : volkInitialize();
    if (loaded != VK_SUCCESS)
      throw NoVulkanDeviceError(std::string("no Vulkan loader found (libvulkan.so.1 could not be loaded)") +
                                vk::kNoDeviceHint);
    volkLoadInstanceOnly(h.instance);
    vkinst.instance = h.instance;
    picked.physical = h.physical_device;
    vkGetPhysicalDeviceProperties(h.physical_device, &picked.props);
    std::uint32_t qn = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(h.physical_device, &qn, nullptr);
    std::vector<VkQueueFamilyProperties> qf(qn);
    vkGetPhysicalDeviceQueueFamilyProperties(h.physical_device, &qn, qf.data());
    const std::string dev_name = picked.props.deviceName;
    if (h.queue_family >= qn)
      throw std::invalid_argument("VulkanHostDevice: queue family " + std::to_string(h.queue_family) +
                                  " requested, but '" + dev_name + "' has " + std::to_string(qn) + " (0.." +
                                  std::to_string(qn - 1) + ")");
    const VkQueueFamilyProperties& fam = qf[h.queue_family];
    if (!(fam.queueFlags & VK_QUEUE_COMPUTE_BIT))
      throw std::invalid_argument("VulkanHostDevice: queue family " + std::to_string(h.queue_family) + " of '" +
                                  dev_name + "' has no compute; the simulation needs a family with compute");
    if (h.queue_index >= fam.queueCount)
      throw std::invalid_argument("VulkanHostDevice: queue index " + std::to_string(h.queue_index) +
                                  " requested, but family " + std::to_string(h.queue_family) + " has " +
                                  std::to_string(fam.queueCount) + " queue(s)");
    picked.queue_family = h.queue_family;
    picked.timestamp_bits = fam.timestampValidBits;
    graphics = (fam.queueFlags & VK_QUEUE_GRAPHICS_BIT) != 0;
    vkGetPhysicalDeviceMemoryProperties(h.physical_device, &memory);
    geometry = graphics && h.geometry_and_transform_feedback;
    if (!geometry)
      geometry_missing = !graphics ? "a graphics queue"
                                   : "geometry shaders and transform feedback, which the host did not enable "
                                     "(VulkanHostDevice::geometry_and_transform_feedback)";
    depth_clamp = h.depth_clamp;
    full_index = h.full_draw_index_uint32;
    device = h.device;
    volkLoadDeviceTable(&table, device);
    volkLoadDevice(device);  // the parts that call volk's global device functions use this device's
    vkGetDeviceQueue(device, h.queue_family, h.queue_index, &queue);
  }

  void init(const VulkanContextOptions& o) {
    const char* hint = o.no_device_hint.empty() ? vk::kNoDeviceHint : o.no_device_hint.c_str();
    log.sink = o.message_sink;
    vkinst = vk::create_instance(o.app_name.c_str(), o.validation, &log, hint, o.instance_extensions);
    if (o.on_instance) o.on_instance(vkinst.instance);
    const vk::QueueFilter accept = o.accept_queue ? vk::QueueFilter(o.accept_queue) : vk::QueueFilter{};
    try {
      picked = vk::pick_device(vkinst.instance, o.device_index, VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT,
                               o.swapchain ? "graphics, compute and present" : "graphics and compute", hint, accept);
      graphics = true;
    } catch (const NoVulkanDeviceError&) {
      if (o.swapchain) throw;  // a window needs graphics
      picked = vk::pick_device(vkinst.instance, o.device_index, VK_QUEUE_COMPUTE_BIT, "compute", hint, accept);
    }
    vkGetPhysicalDeviceMemoryProperties(picked.physical, &memory);

    const char* xfb_extension = VK_EXT_TRANSFORM_FEEDBACK_EXTENSION_NAME;
    const bool has_xfb_ext = has_extension(picked.physical, xfb_extension);
    VkPhysicalDeviceTransformFeedbackFeaturesEXT xfb{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_TRANSFORM_FEEDBACK_FEATURES_EXT};
    VkPhysicalDeviceFeatures2 offered{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    offered.pNext = has_xfb_ext ? &xfb : nullptr;
    vkGetPhysicalDeviceFeatures2(picked.physical, &offered);
    geometry = graphics && offered.features.geometryShader && has_xfb_ext && xfb.transformFeedback;
    if (!geometry)
      geometry_missing = !graphics                          ? "a graphics queue"
                         : !offered.features.geometryShader ? "geometry shaders"
                                                            : "transform feedback (VK_EXT_transform_feedback)";
    depth_clamp = offered.features.depthClamp == VK_TRUE;
    full_index = offered.features.fullDrawIndexUint32 == VK_TRUE;

    std::vector<const char*> extensions;
    if (geometry) extensions.push_back(xfb_extension);
    if (o.swapchain) {
      if (!has_extension(picked.physical, VK_KHR_SWAPCHAIN_EXTENSION_NAME))
        throw NoVulkanDeviceError("the device '" + std::string(picked.props.deviceName) + "' has no " +
                                  VK_KHR_SWAPCHAIN_EXTENSION_NAME + hint);
      extensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
    }
    VkPhysicalDeviceTransformFeedbackFeaturesEXT enabled_xfb{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_TRANSFORM_FEEDBACK_FEATURES_EXT};
    enabled_xfb.transformFeedback = VK_TRUE;
    VkPhysicalDeviceFeatures2 enabled{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    enabled.pNext = geometry ? &enabled_xfb : nullptr;
    enabled.features.geometryShader = geometry ? VK_TRUE : VK_FALSE;
    enabled.features.depthClamp = depth_clamp ? VK_TRUE : VK_FALSE;
    enabled.features.fullDrawIndexUint32 = full_index ? VK_TRUE : VK_FALSE;

    const float priority = 1.0f;
    VkDeviceQueueCreateInfo q{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    q.queueFamilyIndex = picked.queue_family;
    q.queueCount = 1;
    q.pQueuePriorities = &priority;
    VkDeviceCreateInfo ci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    ci.pNext = &enabled;
    ci.queueCreateInfoCount = 1;
    ci.pQueueCreateInfos = &q;
    ci.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
    ci.ppEnabledExtensionNames = extensions.data();
    VK_CHECK(vkCreateDevice(picked.physical, &ci, nullptr, &device));
    volkLoadDeviceTable(&table, device);
    // The parts that call volk's global device functions (VulkanBackend) use this device's.
    volkLoadDevice(device);
    vkGetDeviceQueue(device, picked.queue_family, 0, &queue);
  }
};

VulkanContext::VulkanContext(const VulkanContextOptions& options) : impl_(std::make_unique<Impl>(options)) {}
VulkanContext::VulkanContext(const VulkanHostDevice& host) : impl_(std::make_unique<Impl>(host)) {}
VulkanContext::~VulkanContext() = default;

VkInstance VulkanContext::instance() const { return impl_->vkinst.instance; }
VkPhysicalDevice VulkanContext::physical_device() const { return impl_->picked.physical; }
VkDevice VulkanContext::device() const { return impl_->device; }
VkQueue VulkanContext::queue() const { return impl_->queue; }
std::uint32_t VulkanContext::queue_family() const { return impl_->picked.queue_family; }
const VkAllocationCallbacks* VulkanContext::allocator() const { return impl_->alloc; }
bool VulkanContext::adopted() const { return impl_->adopted; }
bool VulkanContext::has_graphics() const { return impl_->graphics; }
std::uint32_t VulkanContext::timestamp_bits() const { return impl_->picked.timestamp_bits; }
const VkPhysicalDeviceProperties& VulkanContext::properties() const { return impl_->picked.props; }
const VkPhysicalDeviceMemoryProperties& VulkanContext::memory_properties() const { return impl_->memory; }
std::string VulkanContext::device_name() const { return impl_->picked.props.deviceName; }
bool VulkanContext::geometry_route() const { return impl_->geometry; }
const std::string& VulkanContext::geometry_missing() const { return impl_->geometry_missing; }
bool VulkanContext::depth_clamp() const { return impl_->depth_clamp; }
bool VulkanContext::full_draw_index_uint32() const { return impl_->full_index; }
const VolkDeviceTable& VulkanContext::functions() const { return impl_->table; }
bool& VulkanContext::lost() { return impl_->lost; }
std::vector<std::string> VulkanContext::validation_messages() const { return impl_->log.copy(); }

std::shared_ptr<VulkanContext> context_or_new(std::shared_ptr<VulkanContext> given, bool validation, int device_index,
                                              const char* app_name, const char* hint) {
  if (given) return given;
  VulkanContextOptions o;
  if (hint) o.no_device_hint = hint;
  o.validation = validation;
  o.device_index = device_index;
  o.app_name = app_name;
  return std::make_shared<VulkanContext>(o);
}

}  // namespace fluid
