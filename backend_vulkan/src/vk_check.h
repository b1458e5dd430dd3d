// vk_check.h - the backend's sources check every Vulkan call with VK_CHECK, FLUID_VK_CHECK of
// vulkan_helpers.h: a failure names the call and the VkResult.
#pragma once

#include "fluid/vulkan_helpers.h"
#include "fluid/vulkan_volk.h"

#define VK_CHECK(call) FLUID_VK_CHECK(call)
