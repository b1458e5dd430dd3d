#include "backends.h"

#include "fluid/cpu_backend.h"
#include "fluid/terrain.h"
#if FLUID_HAVE_VULKAN
#include "fluid/height_render.h"
#include "fluid/vulkan_backend.h"
#endif
#if FLUID_HAVE_D3D11
#include "fluid/d3d11_backend.h"
#endif

#include <stdexcept>

namespace fluid {

std::vector<std::string> backend_names() {
  std::vector<std::string> names{"cpu"};
#if FLUID_HAVE_VULKAN
  names.push_back("vulkan");
  names.push_back("vulkan-hlsl");  // the same backend running shaders_hlsl/ (glslang's HLSL front end)
#endif
#if FLUID_HAVE_D3D11
  names.push_back("d3d11");
#endif
  return names;
}

HeightField terrain_for(const Scene& scene, const std::string& backend, const BackendOptions& options) {
  [[maybe_unused]] const TerrainSpec& t = scene.terrain;
#if FLUID_HAVE_VULKAN
  if (t.source == TerrainSource::Mesh && t.gpu_render && (backend == "vulkan" || backend == "vulkan-hlsl")) {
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
  if (name == "vulkan" || name == "vulkan-hlsl") {
    VulkanOptions vo;
    vo.validation = options.validation;
    vo.device_index = options.device_index;
    vo.shaders = name == "vulkan-hlsl" ? ShaderSet::Hlsl : ShaderSet::Glsl;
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
    return std::make_unique<D3D11Backend>(std::move(plan), o);
  }
#endif
  std::string allowed;
  for (const auto& n : backend_names()) allowed += (allowed.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown backend '" + name + "' (allowed: " + allowed + ")");
}

}  // namespace fluid
