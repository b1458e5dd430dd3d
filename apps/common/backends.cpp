#include "backends.h"

#include "fluid/cpu_backend.h"
#if FLUID_HAVE_VULKAN
#include "fluid/vulkan_backend.h"
#endif

#include <stdexcept>

namespace fluid {

std::vector<std::string> backend_names() {
  std::vector<std::string> names{"cpu"};
#if FLUID_HAVE_VULKAN
  names.push_back("vulkan");
#endif
  return names;
}

std::unique_ptr<Backend> make_backend(const std::string& name, Plan plan, const BackendOptions& options) {
  if (name == "cpu") return std::make_unique<CpuBackend>(std::move(plan));
#if FLUID_HAVE_VULKAN
  if (name == "vulkan") {
    VulkanOptions vo;
    vo.validation = options.validation;
    vo.device_index = options.device_index;
    return std::make_unique<VulkanBackend>(std::move(plan), vo);
  }
#endif
  std::string allowed;
  for (const auto& n : backend_names()) allowed += (allowed.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown backend '" + name + "' (allowed: " + allowed + ")");
}

}  // namespace fluid
