// The surface passes on Vulkan against the CPU reference of the extraction (surface.cpp): the
// field at every corner of the marked bricks, and the mesh vertex for vertex (matched on the
// grid edge each vertex lies on) and triangle for triangle, on seeded and simulated states.
#include "fluid/camera.h"
#include "fluid/cpu_backend.h"
#include "fluid/policy.h"
#include "fluid/surface.h"
#include "mesh_util.h"
#include "surface_check.h"
#include "test_util.h"
#include "vk_util.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <tuple>
#include <unordered_map>

using namespace fluid;

namespace {

using test::surface_plan;

// The Vulkan mesh of the live particles of `state` against the reference (surface_check.h).
SurfaceMesh check_against_reference(const Scene& scene, const State& state, const Plan* plan_in = nullptr) {
  const Plan plan = plan_in ? *plan_in : surface_plan(scene, static_cast<std::uint32_t>(state.particles.size()));
  auto vk = test::validated_vulkan(plan);
  vk->set_state(state);
  const SurfaceMesh got = test::check_surface_against_reference(*vk, scene, plan, state);
  test::require_no_validation_messages(*vk);
  return got;
}

}  // namespace

TEST_CASE("GPU surface of a seeded block matches the reference mesh", "[surface][vulkan]") {
  const Scene scene = test::small_dam_break();
  const auto ps = seed_particles(scene);
  const SurfaceMesh m = check_against_reference(scene, initial_state(ps));
  REQUIRE(m.triangles.size() > 1000);
  const test::MeshStats s = test::mesh_stats(m);
  CHECK(s.closed());
  CHECK(s.min_area > 1e-12);
}

TEST_CASE("GPU surface of a ball is closed and matches the reference", "[surface][vulkan]") {
  const Scene scene = test::ball_scene();
  const auto ps = test::ball({0.3, 0.3, 0.3}, 8.0 * scene.fluid.spacing, scene.fluid.spacing);
  const SurfaceMesh m = check_against_reference(scene, initial_state(ps));
  const test::MeshStats s = test::mesh_stats(m);
  CHECK(s.closed());
  CHECK(s.min_area > 1e-12);
  CHECK(s.volume > 0.0);
}

TEST_CASE("GPU surface of simulated dam-break states matches the reference", "[surface][vulkan]") {
  // Round and anisotropic kernels (surface.anisotropic).
  const bool aniso = GENERATE(false, true);
  Scene scene = test::small_dam_break();
  scene.surface.anisotropic = aniso;
  // A splashing state: the surge has hit the far wall (0.2 s at dt 2.5e-4).
  for (int steps : {400, 800}) {
    DYNAMIC_SECTION("after " << steps << " CPU steps" << (aniso ? ", anisotropic" : "")) {
      State s = test::cpu_state_after(scene, steps);
      const SurfaceMesh m = check_against_reference(scene, s);
      CHECK(m.triangles.size() > 1000);
    }
  }
}

TEST_CASE("GPU surface with mesh smoothing is the reference mesh smoothed, on both backends", "[surface][vulkan]") {
  Scene scene = test::small_dam_break();
  scene.surface.anisotropic = true;
  scene.surface.mesh_smoothing = 10;
  const State s = test::cpu_state_after(scene, 400);
  const Plan plan = surface_plan(scene, static_cast<std::uint32_t>(s.particles.size()));
  auto vk = test::validated_vulkan(plan);
  vk->set_state(s);
  const SurfaceMesh got = vk->extract_surface();
  CpuBackend cpu(plan);
  cpu.set_state(s);
  const SurfaceMesh ref = cpu.extract_surface();
  // The reference's own: the marching-cubes mesh of the live particles, smoothed.
  SurfaceMesh want =
      extract_surface(scene, std::vector<Particle>(s.particles.begin(), s.particles.begin() + s.step.n_active));
  smooth_mesh(want, 10);
  REQUIRE(ref.positions == want.positions);
  const test::MeshDiff d = test::compare_meshes(ref, got);
  INFO("max position difference " << d.max_position << " m, max normal 1 - cos " << d.max_normal);
  CHECK(d.same_topology);
  CHECK(d.max_position < test::kPositionTolCells * plan.surface_grid.cell);
  CHECK(d.max_normal < test::kNormalTol);
  test::require_no_validation_messages(*vk);
}

TEST_CASE("GPU surface: no live particle, one particle, liquid against every wall", "[surface][vulkan]") {
  SECTION("no live particle: an empty mesh") {
    const Scene scene = test::small_dam_break();
    State s = initial_state(seed_particles(scene));
    s.step.n_active = 0;
    const SurfaceMesh m = check_against_reference(scene, s);
    CHECK(m.triangles.empty());
    CHECK(m.positions.empty());
  }
  SECTION("one particle at h = s: a small closed blob") {
    Scene scene = test::ball_scene();
    scene.fluid.smoothing_ratio = 1.0;
    validate_scene(scene);
    const SurfaceMesh m = check_against_reference(scene, initial_state(test::with_ids({{0.3011, 0.2993, 0.3007}})));
    REQUIRE(!m.triangles.empty());
    CHECK(test::mesh_stats(m).closed());
  }
  SECTION("a box filled to the walls: closed, around the whole box") {
    Scene scene = test::unit_box_scene();
    scene.domain = {{0.0, 0.0, 0.0}, {0.3, 0.2, 0.25}};
    scene.blocks = {{{0.0, 0.0, 0.0}, {0.3, 0.2, 0.25}}};
    validate_scene(scene);
    const SurfaceMesh m = check_against_reference(scene, initial_state(seed_particles(scene)));
    CHECK(test::mesh_stats(m).closed());
    // The surface lies at the walls (the field is ~0.5 there), within the grid's h margin.
    for (const glm::dvec3& x : m.positions)
      for (int a = 0; a < 3; ++a) {
        CHECK(x[a] > scene.domain.min[a] - scene.h());
        CHECK(x[a] < scene.domain.max[a] + scene.h());
      }
  }
}

TEST_CASE("GPU surface of liquid reaching the grid's border matches the reference", "[surface][vulkan]") {
  // A slab running out through the x and z walls, past the grid's border h beyond them (as in
  // test_surface.cpp): the surface is open along the border on both, and the same.
  Scene scene = test::ball_scene();
  scene.domain = {{0.0, 0.0, 0.0}, {0.3, 0.3, 0.3}};
  scene.blocks = {{{0.1, 0.1, 0.1}, {0.2, 0.2, 0.2}}};
  validate_scene(scene);
  const double sp = scene.fluid.spacing;
  std::vector<glm::dvec3> xs;
  for (double x = -0.1; x < 0.45; x += sp)
    for (double z = -0.1; z < 0.45; z += sp)
      for (double y = 0.1; y < 0.2; y += sp) xs.push_back({x, y, z});
  const SurfaceMesh m = check_against_reference(scene, initial_state(test::with_ids(xs)));
  const test::MeshStats st = test::mesh_stats(m);
  CHECK(st.open_edges > 0);
  CHECK(st.excess_edges == 0);
  CHECK(st.flipped == 0);
}

TEST_CASE("GPU surface grows its mesh buffers when the mesh does not fit", "[surface][vulkan]") {
  const Scene scene = test::small_dam_break();
  const auto ps = seed_particles(scene);
  Plan plan = surface_plan(scene, static_cast<std::uint32_t>(ps.size()));
  plan.params.surface.vertex_capacity = 16;
  plan.params.surface.triangle_capacity = 16;
  for (BufferDesc& b : plan.buffers) {
    if (b.id == ResourceId::Vertices) b.count = 16;
    if (b.id == ResourceId::Indices) b.count = 48;
  }
  const SurfaceMesh m = check_against_reference(scene, initial_state(ps), &plan);
  CHECK(m.triangles.size() > 1000);
}

TEST_CASE("the surface passes are in a plan only when asked for", "[surface][vulkan]") {
  Scene scene = test::small_dam_break();
  const auto n = static_cast<std::uint32_t>(seed_particles(scene).size());
  scene.output.surface = false;
  const Plan without = build_plan(scene, n);
  CHECK(!without.has_surface());
  CHECK_THROWS_AS(without.buffer(ResourceId::Field), std::logic_error);
  auto vk = test::validated_vulkan(without);
  CHECK_THROWS_WITH(vk->extract_surface(), Catch::Contains("no surface passes"));
  scene.output.surface = true;
  const Plan with = build_plan(scene, n);
  REQUIRE(with.has_surface());
  CHECK(with.surface_passes.back().name == "surface_generate");
  CHECK(with.buffer(ResourceId::Field).count == std::uint64_t(with.bricks()) * FLUID_GROUP_BRICK);
  // Round kernels: no anisotropy pass, no kernel buffers; anisotropic: the pass after the grid's,
  // the field's variant that reads them, and the two buffers of a particle's kernel.
  const auto has_pass = [](const Plan& p, const std::string& name) {
    return std::any_of(p.surface_passes.begin(), p.surface_passes.end(),
                       [&](const PassDesc& d) { return d.name == name; });
  };
  CHECK_FALSE(has_pass(with, "surface_anisotropy"));
  CHECK_THROWS_AS(with.buffer(ResourceId::AnisoCentre), std::logic_error);
  CHECK(with.surface_passes[with.field_passes() - 1].shader == ShaderId::SurfaceField);
  scene.surface.anisotropic = true;
  const Plan aniso = build_plan(scene, n);
  REQUIRE(has_pass(aniso, "surface_anisotropy"));
  CHECK(aniso.surface_passes[aniso.field_passes() - 1].shader == ShaderId::SurfaceFieldAnisotropic);
  CHECK(aniso.buffer(ResourceId::AnisoCentre).count == n);
  CHECK(aniso.buffer(ResourceId::AnisoShape).count * aniso.buffer(ResourceId::AnisoShape).element_size == 32ull * n);
  scene.surface.anisotropic = false;
  // A surface grid beyond 2^27 corners is a scene error naming the field, before any device.
  Scene huge = scene;
  huge.domain.max = {8.0, 8.0, 8.0};
  huge.surface.cell_ratio = 0.25;
  validate_scene(huge);
  CHECK_THROWS_WITH(build_plan(huge, n), Catch::Contains("surface.cell_ratio") && Catch::Contains("corners"));
  test::require_no_validation_messages(*vk);
}

TEST_CASE("the geometry-shader surface is the compute surface, triangle for triangle", "[surface][vulkan]") {
  Scene scene = test::small_dam_break();
  scene.surface.anisotropic = GENERATE(false, true);
  const State state = test::cpu_state_after(scene, 400);
  auto vk = test::validated_vulkan(surface_plan(scene, static_cast<std::uint32_t>(state.particles.size())));
  REQUIRE(vk->has_geometry_shader_route());  // lavapipe has geometry shaders and transform feedback
  vk->set_state(state);
  const SurfaceMesh welded = vk->extract_surface();
  test::check_soup_matches(vk->surface_geometry_shader(), welded);
  // Again after a change of state (the capture buffer is reused, and grown when too small).
  vk->set_state(initial_state(seed_particles(scene)));
  const SurfaceMesh block = vk->surface_geometry_shader();
  CHECK(block.triangles.size() == vk->extract_surface().triangles.size());
  test::require_no_validation_messages(*vk);
}

TEST_CASE("the surface passes' work follows the liquid, not the domain", "[surface][vulkan]") {
  // A ball of 4 cm radius in a 1.2 m box: the field, classification and generation run over the
  // marked bricks only.
  Scene scene = test::ball_scene();
  scene.domain = {{0.0, 0.0, 0.0}, {1.2, 1.2, 1.2}};
  validate_scene(scene);
  const auto ps = test::ball({0.6, 0.6, 0.6}, 2.0 * scene.fluid.spacing, scene.fluid.spacing);
  const Plan plan = surface_plan(scene, static_cast<std::uint32_t>(ps.size()));
  auto vk = test::validated_vulkan(plan);
  vk->set_state(initial_state(ps));
  const SurfaceMesh m = vk->extract_surface();
  CHECK(!m.triangles.empty());
  gpu::SurfaceCounts counts;
  std::memcpy(&counts, vk->read_buffer(ResourceId::SurfCounts).data(), sizeof counts);
  // The ball and h around it span 2 (r + h) / cell = 17 cells, at most 6 bricks a side (with the
  // cube margin), 216 of the box's 24^3 = 13824 (91 measured).
  INFO("marked bricks " << counts.dispatch.w << " of " << plan.bricks());
  CHECK(counts.dispatch.w <= 216);
  CHECK(counts.dispatch.w >= 27);
  CHECK(counts.n_triangles == m.triangles.size());
  test::require_no_validation_messages(*vk);
}

namespace {

// The pixels (centres) covered by the mesh's triangles seen through the camera: a plain CPU
// rasteriser of the projected triangles, both windings.
std::vector<std::uint8_t> coverage(const SurfaceMesh& m, const Camera& cam, const Box& domain, std::uint32_t w,
                                   std::uint32_t h) {
  std::vector<std::uint8_t> mask(std::size_t(w) * h, 0);
  for (const glm::uvec3& t : m.triangles) {
    Projected p[3];
    for (int k = 0; k < 3; ++k) p[k] = project(cam, domain, w, h, m.positions[t[k]]);
    const double area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y);
    if (area == 0.0) continue;
    const auto lo_x = std::max(0, int(std::floor(std::min({p[0].x, p[1].x, p[2].x}))));
    const auto hi_x = std::min(int(w) - 1, int(std::ceil(std::max({p[0].x, p[1].x, p[2].x}))));
    const auto lo_y = std::max(0, int(std::floor(std::min({p[0].y, p[1].y, p[2].y}))));
    const auto hi_y = std::min(int(h) - 1, int(std::ceil(std::max({p[0].y, p[1].y, p[2].y}))));
    for (int y = lo_y; y <= hi_y; ++y)
      for (int x = lo_x; x <= hi_x; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        double e[3];
        for (int k = 0; k < 3; ++k) {
          const Projected& a = p[k];
          const Projected& b = p[(k + 1) % 3];
          e[k] = ((b.x - a.x) * (py - a.y) - (px - a.x) * (b.y - a.y)) / area;
        }
        if (e[0] >= 0 && e[1] >= 0 && e[2] >= 0) mask[std::size_t(y) * w + x] = 1;
      }
  }
  return mask;
}

}  // namespace

TEST_CASE("the geometry-shader surface drawn covers what the compute mesh covers", "[surface][vulkan]") {
  const Scene scene = test::small_dam_break();
  const State state = test::cpu_state_after(scene, 400);
  auto vk = test::validated_vulkan(surface_plan(scene, static_cast<std::uint32_t>(state.particles.size())));
  vk->set_state(state);
  const std::uint32_t w = 320, h = 200;
  const Camera cam = default_camera(scene.domain, 45.0, double(w) / h);
  const ClipRange clip = clip_range(cam, scene.domain);
  const glm::dmat4 view_proj = projection_matrix(cam, double(w) / h, clip.near, clip.far) * view_matrix(cam);
  const std::array<float, 4> background{1.0f, 1.0f, 1.0f, 1.0f};
  const Image img = vk->draw_surface_geometry_shader(view_proj, w, h, background);
  REQUIRE(img.width == w);
  REQUIRE(img.rgba.size() == std::size_t(w) * h * 4);
  const std::vector<std::uint8_t> want = coverage(vk->extract_surface(), cam, scene.domain, w, h);
  std::size_t covered = 0, differ = 0, lit_min = 255, lit_max = 0;
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) {
      const std::uint8_t* px = img.pixel(x, y);
      const bool drawn = !(px[0] == 255 && px[1] == 255 && px[2] == 255);
      covered += want[std::size_t(y) * w + x];
      differ += drawn != (want[std::size_t(y) * w + x] != 0);
      if (drawn) lit_min = std::min<std::size_t>(lit_min, px[2]), lit_max = std::max<std::size_t>(lit_max, px[2]);
    }
  INFO(covered << " pixels covered by the compute mesh, " << differ << " differ; blue " << lit_min << ".." << lit_max);
  CHECK(covered > 5000);
  // Only along the silhouette's edges may a pixel centre fall on the other side (rounding).
  CHECK(differ < covered / 100);
  CHECK(lit_max - lit_min > 60);  // shaded, not flat
  test::require_no_validation_messages(*vk);
}
