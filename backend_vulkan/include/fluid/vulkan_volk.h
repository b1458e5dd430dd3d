// vulkan_volk.h - volk as the library and the programs that call Vulkan through the library's
// loader (the renderer, fluidview) include it: every volk symbol renamed (vkFoo -> fluid_vkFoo,
// volkFoo -> fluid_volkFoo; the generated fluid_volk_names.h, cmake/FluidVolkNames.cmake), so
// that a host program linking the library can call Vulkan through the system loader or a volk
// of its own without a clash of names. Include this, never <volk.h>; link fluid_volk (its
// include folders and VK_NO_PROTOTYPES). A VulkanContext's functions() is a table of these.
#pragma once

#include "fluid_volk_names.h"

#include <volk.h>
