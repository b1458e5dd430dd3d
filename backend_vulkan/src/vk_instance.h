// vk_instance.h - the Vulkan instance every part of the backend starts from: loader through
// volk, portability enumeration when offered, and the Khronos validation layer with a messenger
// that collects its messages when asked.
#pragma once

#include "fluid/vulkan_helpers.h"  // memory_type, layout_barrier
#include "fluid/vulkan_volk.h"

#include <functional>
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
  std::function<void(const std::string&)> sink;  // also each message to it, as it arrives (may be empty)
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

// Throws NoVulkanDeviceError (ending in `hint`) without a loader or a driver, or when one of
// `extensions` (e.g. a window system's surface extensions) is not offered; VulkanError when
// validation is asked for but the layer is not installed. `log` must outlive the instance.
Instance create_instance(const char* app_name, bool validation, MessageLog* log, const char* hint = kNoDeviceHint,
                         const std::vector<const char*>& extensions = {});

// Ranking for picking a physical device: discrete > integrated > virtual > CPU > other.
int device_preference(VkPhysicalDeviceType t);

struct PickedDevice {
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties props{};
  std::uint32_t queue_family = 0;
  std::uint32_t timestamp_bits = 0;  // of that queue family
};

// The device `index` (-1: the best by device_preference, then timestamp support) with a queue
// family offering `queue_flags` (and accepted by `accept`, when given: e.g. one that can present
// to a window); its first such family. Throws NoVulkanDeviceError naming `queue_kind` (e.g.
// "compute"), ending in `hint`.
using QueueFilter = std::function<bool(VkPhysicalDevice, std::uint32_t family)>;
PickedDevice pick_device(VkInstance instance, int index, VkQueueFlags queue_flags, const char* queue_kind,
                         const char* hint = kNoDeviceHint, const QueueFilter& accept = {});

// The functions submit_and_wait calls: the global ones (volkLoadDevice) or a VolkDeviceTable's.
struct SubmitFunctions {
  PFN_vkResetFences reset_fences;
  PFN_vkQueueSubmit queue_submit;
  PFN_vkWaitForFences wait_for_fences;
};

// Submits `cmd` and waits for `fence` (reset first) at most timeout_s. A lost device or a
// timeout sets `lost` (waiting for idle could then block for ever); a timeout throws VulkanError
// saying that the GPU did not finish `what` on `device_name`.
void submit_and_wait(const SubmitFunctions& f, VkDevice device, VkQueue queue, VkCommandBuffer cmd, VkFence fence,
                     double timeout_s, const std::string& what, const char* device_name, bool& lost);

}  // namespace fluid::vk
