#include "vk_instance.h"

#include "fluid/vulkan_backend.h"
#include "vk_check.h"

#include <algorithm>
#include <cstdio>
#include <cstring>

namespace fluid::vk {

const char* const kNoDeviceHint =
    "; install a Vulkan driver (on Debian, the package mesa-vulkan-drivers provides lavapipe, a software Vulkan "
    "device), or use the CPU reference backend, which needs none";

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                          VkDebugUtilsMessageTypeFlagsEXT,
                                          const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* log = static_cast<MessageLog*>(user);
  const char* level = severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT ? "error" : "warning";
  std::string msg = std::string("[validation ") + level + "] " + (data && data->pMessage ? data->pMessage : "");
  std::fprintf(stderr, "%s\n", msg.c_str());
  std::lock_guard lock(log->mutex);
  if (log->sink) log->sink(msg);
  log->messages.push_back(std::move(msg));
  return VK_FALSE;
}

}  // namespace

void Instance::destroy() {
  if (messenger) vkDestroyDebugUtilsMessengerEXT(instance, messenger, nullptr);
  if (instance) vkDestroyInstance(instance, nullptr);
  messenger = VK_NULL_HANDLE;
  instance = VK_NULL_HANDLE;
}

int device_preference(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 4;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 3;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 1;
    default: return 0;
  }
}

PickedDevice pick_device(VkInstance instance, int index, VkQueueFlags queue_flags, const char* queue_kind,
                         const char* hint, const QueueFilter& accept) {
  std::uint32_t n = 0;
  VK_CHECK(vkEnumeratePhysicalDevices(instance, &n, nullptr));
  std::vector<VkPhysicalDevice> devices(n);
  VK_CHECK(vkEnumeratePhysicalDevices(instance, &n, devices.data()));
  if (devices.empty()) throw NoVulkanDeviceError(std::string("no Vulkan device found") + hint);
  if (index >= static_cast<int>(devices.size()))
    throw NoVulkanDeviceError("Vulkan device index " + std::to_string(index) + " requested, but only " +
                              std::to_string(devices.size()) + " device(s) exist");
  PickedDevice best;
  int best_score = -1;
  for (std::size_t i = 0; i < devices.size(); ++i) {
    if (index >= 0 && static_cast<int>(i) != index) continue;
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(devices[i], &p);
    std::uint32_t qn = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(devices[i], &qn, nullptr);
    std::vector<VkQueueFamilyProperties> qf(qn);
    vkGetPhysicalDeviceQueueFamilyProperties(devices[i], &qn, qf.data());
    for (std::uint32_t q = 0; q < qn; ++q) {
      if ((qf[q].queueFlags & queue_flags) != queue_flags) continue;
      if (accept && !accept(devices[i], q)) continue;
      const int score = device_preference(p.deviceType) * 2 + (qf[q].timestampValidBits > 0 ? 1 : 0);
      if (score > best_score) {
        best_score = score;
        best = {devices[i], p, q, qf[q].timestampValidBits};
      }
      break;
    }
  }
  if (!best.physical) throw NoVulkanDeviceError(std::string("no Vulkan device has a ") + queue_kind + " queue" + hint);
  return best;
}

Instance create_instance(const char* app_name, bool validation, MessageLog* log, const char* hint,
                         const std::vector<const char*>& wanted) {
  if (volkInitialize() != VK_SUCCESS)
    throw NoVulkanDeviceError(std::string("no Vulkan loader found (libvulkan.so.1 could not be loaded)") + hint);
  std::vector<const char*> layers, extensions;
  std::uint32_t n = 0;
  VK_CHECK(vkEnumerateInstanceExtensionProperties(nullptr, &n, nullptr));
  std::vector<VkExtensionProperties> available(n);
  VK_CHECK(vkEnumerateInstanceExtensionProperties(nullptr, &n, available.data()));
  VkInstanceCreateFlags flags = 0;
  if (std::any_of(available.begin(), available.end(), [](const VkExtensionProperties& e) {
        return std::strcmp(e.extensionName, VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME) == 0;
      })) {
    extensions.push_back(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);
    flags |= VK_INSTANCE_CREATE_ENUMERATE_PORTABILITY_BIT_KHR;
  }
  for (const char* w : wanted) {
    if (std::none_of(available.begin(), available.end(),
                     [w](const VkExtensionProperties& e) { return std::strcmp(e.extensionName, w) == 0; }))
      throw NoVulkanDeviceError(std::string("the Vulkan loader offers no ") + w + " instance extension" + hint);
    extensions.push_back(w);
  }
  if (validation) {
    VK_CHECK(vkEnumerateInstanceLayerProperties(&n, nullptr));
    std::vector<VkLayerProperties> lp(n);
    VK_CHECK(vkEnumerateInstanceLayerProperties(&n, lp.data()));
    if (std::none_of(lp.begin(), lp.end(),
                     [](const VkLayerProperties& l) { return std::strcmp(l.layerName, kValidationLayer) == 0; }))
      throw VulkanError(std::string("validation was requested but ") + kValidationLayer +
                        " is not installed (Debian package vulkan-validationlayers)");
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }

  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = app_name;
  app.pEngineName = "fluid";
  app.apiVersion = VK_API_VERSION_1_1;
  VkDebugUtilsMessengerCreateInfoEXT dbg{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  dbg.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  dbg.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  dbg.pfnUserCallback = &on_message;
  dbg.pUserData = log;

  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ci.pNext = validation ? &dbg : nullptr;  // also covers instance creation itself
  ci.flags = flags;
  ci.pApplicationInfo = &app;
  ci.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  ci.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  ci.ppEnabledExtensionNames = extensions.data();
  Instance out;
  const VkResult r = vkCreateInstance(&ci, nullptr, &out.instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
    throw NoVulkanDeviceError(std::string("no Vulkan driver is installed (vkCreateInstance: "
                                          "VK_ERROR_INCOMPATIBLE_DRIVER)") +
                              hint);
  VK_CHECK(r);
  volkLoadInstanceOnly(out.instance);  // loader trampolines: safe beside another live instance
  if (validation) {
    const VkResult m = vkCreateDebugUtilsMessengerEXT(out.instance, &dbg, nullptr, &out.messenger);
    if (m != VK_SUCCESS) {
      out.destroy();
      VK_CHECK(m);
    }
  }
  return out;
}

void submit_and_wait(const SubmitFunctions& f, VkDevice device, VkQueue queue, VkCommandBuffer cmd, VkFence fence,
                     double timeout_s, const std::string& what, const char* device_name, bool& lost) {
  VK_CHECK(f.reset_fences(device, 1, &fence));
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  const VkResult sr = f.queue_submit(queue, 1, &si, fence);
  if (sr == VK_ERROR_DEVICE_LOST) lost = true;
  VK_CHECK(sr);
  const auto timeout_ns = static_cast<std::uint64_t>(timeout_s * 1e9);
  const VkResult r = f.wait_for_fences(device, 1, &fence, VK_TRUE, timeout_ns);
  if (r == VK_TIMEOUT || r == VK_ERROR_DEVICE_LOST) lost = true;
  if (r == VK_TIMEOUT)
    throw VulkanError("the GPU did not finish " + what + " within " + std::to_string(timeout_s) + " s (the device '" +
                      std::string(device_name) + "')");
  VK_CHECK(r);
}

}  // namespace fluid::vk
