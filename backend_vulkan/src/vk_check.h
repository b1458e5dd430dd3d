// vk_check.h - every Vulkan call is checked; a failure names the call and the VkResult.
#pragma once

#include "fluid_volk.h"

#include <string>

namespace fluid::vk {

const char* result_name(VkResult r);
[[noreturn]] void fail(const char* call, VkResult r, const char* file, int line);

}  // namespace fluid::vk

#define VK_CHECK(call)                                                                                  \
  do {                                                                                                  \
    const VkResult vk_check_result_ = (call);                                                           \
    if (vk_check_result_ != VK_SUCCESS) ::fluid::vk::fail(#call, vk_check_result_, __FILE__, __LINE__); \
  } while (0)
