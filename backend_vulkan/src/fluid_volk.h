// fluid_volk.h - volk as this library's sources include it: every volk symbol renamed (vkFoo ->
// fluid_vkFoo, volkFoo -> fluid_volkFoo; the generated fluid_volk_names.h,
// cmake/FluidVolkNames.cmake), so that a host program linking the library can call Vulkan
// through the system loader or a volk of its own without a clash of names. Include this, never
// <volk.h>, in the library and in the apps that use its internal headers.
#pragma once

#include "fluid_volk_names.h"

#include <volk.h>
