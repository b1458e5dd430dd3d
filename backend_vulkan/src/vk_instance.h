// vk_instance.h - the Vulkan instance every part of the backend starts from: loader through
// volk, portability enumeration when offered, and the Khronos validation layer with a messenger
// that collects its messages when asked.
#pragma once

#include <volk.h>

#include <mutex>
#include <string>
#include <vector>

namespace fluid::vk {

// Appended to every "no device" error: what to do about it.
extern const char* const kNoDeviceHint;

// The validation layer's messages, also printed to stderr as they come.
struct MessageLog {
  mutable std::mutex mutex;
  std::vector<std::string> messages;
  std::vector<std::string> copy() const {
    std::lock_guard lock(mutex);
    return messages;
  }
};

struct Instance {
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  void destroy();  // idempotent
};

// Throws NoVulkanDeviceError (ending in `hint`) without a loader or a driver, VulkanError when
// validation is asked for but the layer is not installed. `log` must outlive the instance.
Instance create_instance(const char* app_name, bool validation, MessageLog* log, const char* hint = kNoDeviceHint);

// Ranking for picking a physical device: discrete > integrated > virtual > CPU > other.
int device_preference(VkPhysicalDeviceType t);

// The first memory type among `bits` with all of `want`; VulkanError if there is none.
std::uint32_t memory_type(const VkPhysicalDeviceMemoryProperties& props, std::uint32_t bits,
                          VkMemoryPropertyFlags want);

struct PickedDevice {
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties props{};
  std::uint32_t queue_family = 0;
  std::uint32_t timestamp_bits = 0;  // of that queue family
};

// The device `index` (-1: the best by device_preference, then timestamp support) with a queue
// family offering `queue_flags`; its first such family. Throws NoVulkanDeviceError naming
// `queue_kind` (e.g. "compute"), ending in `hint`.
PickedDevice pick_device(VkInstance instance, int index, VkQueueFlags queue_flags, const char* queue_kind,
                         const char* hint = kNoDeviceHint);

}  // namespace fluid::vk
