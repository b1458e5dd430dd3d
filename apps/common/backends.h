// backends.h - pick a backend by name: "cpu" (the double-precision reference) or "vulkan".
#pragma once

#include "fluid/backend.h"

#include <memory>
#include <string>
#include <vector>

namespace fluid {

struct BackendOptions {
  bool validation = false;  // Vulkan: enable the Khronos validation layer
  int device_index = -1;    // Vulkan: physical device; -1 picks the best
};

std::vector<std::string> backend_names();
// Throws std::invalid_argument naming the allowed backends for an unknown name, and the
// backend's own errors (e.g. NoVulkanDeviceError) when it cannot start.
std::unique_ptr<Backend> make_backend(const std::string& name, Plan plan, const BackendOptions& options = {});

}  // namespace fluid
