#include "backends.h"

#include "fluid/cpu_backend.h"
#include "fluid/terrain.h"
#if FLUID_HAVE_VULKAN
#include "fluid/height_render.h"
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

HeightField terrain_for(const Scene& scene, const std::string& backend, const BackendOptions& options) {
  [[maybe_unused]] const TerrainSpec& t = scene.terrain;
#if FLUID_HAVE_VULKAN
  if (t.source == TerrainSource::Mesh && t.gpu_render && backend == "vulkan") {
    TriangleMesh mesh = load_obj(t.path);
    for (glm::dvec3& v : mesh.vertices) v = v * t.mesh_scale + t.mesh_offset;
    VulkanOptions vo;
    vo.validation = options.validation;
    vo.device_index = options.device_index;
    return render_height_field_vulkan(mesh, t.min, t.max, t.resolution, scene.domain.min.y, scene.domain.max.y, vo);
  }
#endif
  (void)backend, (void)options;
  return scene.terrain.present() ? build_height_field(scene) : HeightField{};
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
