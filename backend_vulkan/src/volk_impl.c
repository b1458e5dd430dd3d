/* volk_impl.c - volk's loader functions, compiled once from its single header (volk.h defines
   them under VOLK_IMPLEMENTATION). Only volk.h is needed: Debian's libvulkan-volk-dev and vcpkg's
   volk both install it. */
#define VOLK_IMPLEMENTATION
#include "fluid/vulkan_volk.h"
