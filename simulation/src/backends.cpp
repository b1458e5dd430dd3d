#include "fluid/backends.h"

#include "fluid/cpu_backend.h"
#include "fluid/terrain.h"
#if FLUID_HAVE_VULKAN
#include "fluid/height_render.h"
#include "fluid/vulkan_backend.h"
#endif
#if FLUID_HAVE_D3D11
#include "fluid/d3d11_backend.h"
#endif

#include <algorithm>
#include <stdexcept>

namespace fluid {

std::vector<std::string> backend_names() {
  std::vector<std::string> names{"cpu"};
#if FLUID_HAVE_VULKAN
  names.push_back("vulkan");
#endif
#if FLUID_HAVE_D3D11
  names.push_back("d3d11");
#endif
  return names;
}

HeightField bake_terrain(const Scene& scene, const BackendOptions& options) {
  const TerrainSpec& t = scene.terrain;
  if (!t.present()) return {};
  if (t.source != TerrainSource::Mesh || !t.gpu_render) return build_height_field(scene);
  const std::string what = "terrain: the mesh " + t.path +
                           " has \"render\": \"gpu\", which bakes its height map with the Vulkan height renderer for "
                           "every backend";
  const std::string instead = "; set \"render\": \"cpu\" in the scene's terrain.mesh to rasterise it on the CPU";
#if FLUID_HAVE_VULKAN
  TriangleMesh mesh = load_obj(t.path);
  for (glm::dvec3& v : mesh.vertices) v = v * t.mesh_scale + t.mesh_offset;
  VulkanOptions vo;
  vo.context = options.vulkan_context;
  vo.validation = options.validation;
  vo.device_index = options.device_index;
  try {
    return render_height_field_vulkan(mesh, t.min, t.max, t.resolution, scene.domain.min.y, scene.domain.max.y, vo);
  } catch (const NoVulkanDeviceError& e) {
    const std::string why = e.what();  // (the renderer's own hint may name "render": "cpu" already)
    throw NoVulkanDeviceError(what + ", and there is no Vulkan device: " + why +
                              (why.find("\"render\": \"cpu\"") == std::string::npos ? instead : ""));
  }
#else
  (void)options;
  throw std::runtime_error(what + ", and this build leaves the Vulkan backend out (FLUID_BUILD_VULKAN=OFF)" + instead);
#endif
}

HeightField terrain_for(const Scene& scene, const std::string& backend, const BackendOptions& options) {
  const TerrainSpec& t = scene.terrain;
  const bool vulkan = backend == "vulkan";
  if (t.source == TerrainSource::Mesh && t.gpu_render && vulkan) return bake_terrain(scene, options);
  return t.present() ? build_height_field(scene) : HeightField{};
}

void check_backend_name(const std::string& name) {
  const std::vector<std::string> names = backend_names();
  if (std::find(names.begin(), names.end(), name) != names.end()) return;
  std::string allowed;
  for (const auto& n : names) allowed += (allowed.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown backend '" + name + "' (allowed: " + allowed + ")");
}

std::unique_ptr<Backend> make_backend(const std::string& name, Plan plan,
                                      [[maybe_unused]] const BackendOptions& options) {
  if (name == "cpu") return std::make_unique<CpuBackend>(std::move(plan));
#if FLUID_HAVE_VULKAN
  if (name == "vulkan") {
    VulkanOptions vo;
    vo.context = options.vulkan_context;
    vo.validation = options.validation;
    vo.device_index = options.device_index;
    vo.lose_device_at = options.vulkan_lose_device_at;
    return std::make_unique<VulkanBackend>(std::move(plan), vo);
  }
#endif
#if FLUID_HAVE_D3D11
  if (name == "d3d11") {
    D3D11Options o;
    o.warp = options.warp;
    o.adapter_index = options.device_index;
    o.debug_layer = options.validation;
    o.shader_dir = options.shader_dir;
    o.host_device = options.d3d11_device;
    o.host_context = options.d3d11_context;
    return std::make_unique<D3D11Backend>(std::move(plan), o);
  }
#endif
  check_backend_name(name);
  throw std::logic_error("backend '" + name + "' is listed but not made");
}

}  // namespace fluid
