// surface.cpp - `fluidsim surface SCENE PARTICLES.ply`: the surface of one saved snapshot (a
// particles PLY that `fluidsim run` wrote) by the CPU reference extraction, with the scene's
// surface settings or the ones given, and how it holds together: triangles, connected components
// and the largest one's share, the volume it encloses, and the particles' largest cluster (linked
// within 1.5 spacings). Optionally writes the mesh (OBJ, or PLY by the extension) and a picture
// of it with the scene's render settings (Vulkan).
#include "exit_codes.h"
#include "scene_arg.h"
#include "fluid/backends.h"
#include "fluid/outputs.h"
#include "fluid/surface.h"
#if FLUID_HAVE_VULKAN
#include "fluid/scene_render.h"
#endif

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

namespace fluid {

int surface_command(const std::string& scene_path, const std::string& ply_path, std::optional<bool> anisotropic,
                    std::optional<double> smoothing, std::optional<double> max_stretch,
                    std::optional<std::uint32_t> mesh_smoothing, const std::string& out_path,
                    const std::string& png_path) {
  return with_exit_codes([&] {
    Scene scene = load_scene_arg(scene_path);
    if (anisotropic) scene.surface.anisotropic = *anisotropic;
    if (smoothing) scene.surface.centre_smoothing = *smoothing;
    if (max_stretch) scene.surface.max_stretch = *max_stretch;
    if (mesh_smoothing) scene.surface.mesh_smoothing = *mesh_smoothing;
    validate_scene(scene);
    const Snapshot snap = read_ply(ply_path);
    SurfaceMesh mesh = extract_surface(scene, snap.particles, scene.surface.cell_ratio);
    smooth_mesh(mesh, scene.surface.mesh_smoothing);
    const MeshShape shape = mesh_shape(mesh);
    const double cluster = largest_cluster_share(snap.particles, 1.5 * scene.fluid.spacing);
    std::printf(
        "surface of %s (%zu particles), %s kernels (centre smoothing %g, max stretch %g), cell ratio %g, %u "
        "iterations of mesh smoothing\n",
        ply_path.c_str(), snap.particles.size(), scene.surface.anisotropic ? "anisotropic" : "round",
        scene.surface.centre_smoothing, scene.surface.max_stretch, scene.surface.cell_ratio,
        scene.surface.mesh_smoothing);
    std::printf("triangles %zu, vertices %zu, components %zu, largest component %.1f%% of the triangles\n",
                shape.triangles, mesh.positions.size(), shape.components, 100.0 * shape.largest_share());
    std::printf("enclosed volume %.6g m^3 (the particles' %.6g m^3)\n", shape.volume,
                double(snap.particles.size()) * scene.particle_volume());
    std::printf("largest particle cluster (linked within 1.5 spacings) %.1f%% of the particles\n", 100.0 * cluster);
    if (!out_path.empty()) {
      if (std::filesystem::path(out_path).extension() == ".ply") write_mesh_ply(out_path, mesh);
      else write_obj(out_path, mesh);
      std::printf("wrote %s\n", out_path.c_str());
    }
    if (!png_path.empty()) {
#if FLUID_HAVE_VULKAN
      const HeightField terrain = bake_terrain(scene);
      SceneRenderer renderer(scene.render.width, scene.render.height);
      write_png(png_path, renderer.render(scene_render_input(scene, &terrain, &mesh, &snap.particles)));
      std::printf("wrote %s\n", png_path.c_str());
#else
      throw std::runtime_error("--render needs the Vulkan backend, which this build leaves out");
#endif
    }
    return 0;
  });
}

}  // namespace fluid
