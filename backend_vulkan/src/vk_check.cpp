#include "vk_check.h"

#include "fluid/vulkan_backend.h"

#include <filesystem>

namespace fluid::vk {

const char* result_name(VkResult r) {
  switch (r) {
#define FLUID_VK_RESULT(x) \
  case x: return #x;
    FLUID_VK_RESULT(VK_SUCCESS)
    FLUID_VK_RESULT(VK_NOT_READY)
    FLUID_VK_RESULT(VK_TIMEOUT)
    FLUID_VK_RESULT(VK_EVENT_SET)
    FLUID_VK_RESULT(VK_EVENT_RESET)
    FLUID_VK_RESULT(VK_INCOMPLETE)
    FLUID_VK_RESULT(VK_ERROR_OUT_OF_HOST_MEMORY)
    FLUID_VK_RESULT(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    FLUID_VK_RESULT(VK_ERROR_INITIALIZATION_FAILED)
    FLUID_VK_RESULT(VK_ERROR_DEVICE_LOST)
    FLUID_VK_RESULT(VK_ERROR_MEMORY_MAP_FAILED)
    FLUID_VK_RESULT(VK_ERROR_LAYER_NOT_PRESENT)
    FLUID_VK_RESULT(VK_ERROR_EXTENSION_NOT_PRESENT)
    FLUID_VK_RESULT(VK_ERROR_FEATURE_NOT_PRESENT)
    FLUID_VK_RESULT(VK_ERROR_INCOMPATIBLE_DRIVER)
    FLUID_VK_RESULT(VK_ERROR_TOO_MANY_OBJECTS)
    FLUID_VK_RESULT(VK_ERROR_FORMAT_NOT_SUPPORTED)
    FLUID_VK_RESULT(VK_ERROR_FRAGMENTED_POOL)
    FLUID_VK_RESULT(VK_ERROR_UNKNOWN)
    FLUID_VK_RESULT(VK_ERROR_OUT_OF_POOL_MEMORY)
    FLUID_VK_RESULT(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    FLUID_VK_RESULT(VK_ERROR_FRAGMENTATION)
    FLUID_VK_RESULT(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
    FLUID_VK_RESULT(VK_ERROR_INVALID_SHADER_NV)
#undef FLUID_VK_RESULT
    default: return "unknown VkResult";
  }
}

void fail(const char* call, VkResult r, const char* file, int line) {
  throw VulkanError(std::string(call) + " failed with " + result_name(r) + " (" + std::to_string(r) + ") at " +
                    std::filesystem::path(file).filename().string() + ":" + std::to_string(line));
}

}  // namespace fluid::vk
