// Collision with the height map (docs/method.md §2): no penetration on extreme terrain, the first of
// several crossings, the coefficient c, Vulkan against the CPU reference, and the map's textures
// sampled as the reference samples its arrays.
#include "fluid/collision.h"
#include "fluid/compare.h"
#include "fluid/outputs.h"
#include "fluid/policy.h"
#include "pass_check.h"
#include "runner.h"
#include "test_util.h"
#include "vk_util.h"

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <cmath>
#include <optional>
#include <string>

using namespace fluid;
using namespace fluid::test;

namespace {

TerrainShape shape(ShapeType type) {
  TerrainShape s;
  s.type = type;
  return s;
}

// A 0.6 x H x 0.3 m box with a block of 2000 particles above a terrain of the given shapes.
Scene terrain_scene(std::vector<TerrainShape> shapes, glm::uvec2 resolution, double height = 1.0,
                    double block_y = 0.5) {
  Scene s;
  s.name = "terrain_test";
  s.domain = {{0.0, 0.0, 0.0}, {0.6, height, 0.3}};
  s.fluid.spacing = 0.02;
  s.fluid.viscosity = 0.2;
  s.blocks = {{{0.1, block_y, 0.05}, {0.5, block_y + 0.2, 0.25}}};
  s.time.cfl = 0.4;
  s.terrain.source = TerrainSource::Shapes;
  s.terrain.min = {0.0, 0.0};
  s.terrain.max = {0.6, 0.3};
  s.terrain.resolution = resolution;
  s.terrain.shapes = std::move(shapes);
  validate_scene(s);
  return s;
}

TerrainShape plane(double h) {
  auto s = shape(ShapeType::Plane);
  s.height = h;
  return s;
}

struct Extreme {
  const char* name;
  Scene scene;
  double drop_speed;      // initial downward speed of the block, m/s
  double duration = 0.3;  // s: the block has landed and spread by then
};

std::vector<Extreme> extreme_terrains() {
  std::vector<Extreme> out;
  {
    auto cliff = shape(ShapeType::Step);
    cliff.point = {0.3, 0.0};
    cliff.direction = {1.0, 0.0};
    cliff.height = 0.3;
    out.push_back({"a vertical cliff", terrain_scene({plane(0.1), cliff}, {240, 120}), 0.0});
  }
  {
    auto spikes = shape(ShapeType::Spikes);
    spikes.spacing = 0.015;  // narrower than the particle spacing (0.02)
    spikes.radius = 0.006;
    spikes.height = 0.25;
    out.push_back({"spikes narrower than the spacing", terrain_scene({plane(0.05), spikes}, {240, 120}), 0.0});
  }
  {
    auto noise = shape(ShapeType::Noise);
    noise.wavelength = 0.005;  // two texels
    noise.amplitude = 0.15;
    noise.seed = 11;
    out.push_back({"high-frequency noise", terrain_scene({plane(0.1), noise}, {240, 120}), 0.0});
  }
  {
    auto pit = shape(ShapeType::Pit);
    pit.point = {0.3, 0.15};
    pit.radius = 0.03;  // 1.5 particle spacings
    pit.depth = 0.3;
    out.push_back({"a deep narrow pit", terrain_scene({plane(0.35), pit}, {240, 120}), 0.0});
  }
  {
    auto slope = shape(ShapeType::Slope);
    slope.angle_deg = 80.0;
    slope.point = {0.25, 0.0};
    slope.direction = {1.0, 0.0};
    out.push_back({"an 80-degree slope", terrain_scene({slope}, {240, 120}, 4.0, 2.5), 0.0, 0.75});
  }
  {
    auto spikes = shape(ShapeType::Spikes);
    spikes.spacing = 0.03;
    spikes.radius = 0.012;
    spikes.height = 0.2;
    out.push_back({"a high-speed drop onto spikes", terrain_scene({plane(0.05), spikes}, {240, 120}, 3.0, 2.5), 30.0});
  }
  return out;
}

std::vector<Particle> seeded(const Extreme& e) {
  auto ps = seed_particles(e.scene);
  for (auto& p : ps) p.velocity = {0.0, -e.drop_speed, 0.0};
  return ps;
}

// Particles below the map. On the device positions and heights are floats: a particle the
// device put at its float surface + eps may sit up to a few float ulps (1e-7 m here) below the
// double surface, so the device's count uses -1e-6 m.
std::uint64_t below(const HeightField& f, const std::vector<Particle>& ps, double margin) {
  std::uint64_t n = 0;
  for (const auto& p : ps) n += terrain_clearance(f, p.position) < -margin;
  return n;
}

}  // namespace

TEST_CASE("no particle ends below extreme terrain on the CPU reference", "[collision]") {
  // On both solvers (DFSPH at its CFL factor 0.5, its step's own bounds).
  const Solver solver = GENERATE(Solver::Wcsph, Solver::Dfsph);
  for (Extreme e : extreme_terrains()) {
    if (solver == Solver::Dfsph) e.scene.fluid.solver = Solver::Dfsph, e.scene.time.cfl = 0.5;
    DYNAMIC_SECTION(e.name << (solver == Solver::Dfsph ? " (DFSPH)" : "")) {
      const auto ps = seeded(e);
      const Plan plan = build_plan(e.scene, static_cast<std::uint32_t>(ps.size()));
      REQUIRE(plan.passes.back().name == "terrain_collision");
      CpuBackend cpu(plan);
      cpu.set_state(initial_state(ps));
      double t = 0.0;
      std::uint64_t worst = 0;
      int steps = 0;
      double max_ratio = 0.0;
      std::optional<std::string> blew_up;  // the runner's blow-up check (runner.h), at every step
      while (t < e.duration && steps < 5000) {
        t += cpu.step().dt;
        ++steps;
        const Snapshot snap = cpu.snapshot();
        worst = std::max(worst, below(plan.terrain, snap.particles, 0.0));
        if (!blew_up) blew_up = find_blow_up(snap, e.scene);
        for (double rho : snap.density) max_ratio = std::max(max_ratio, rho / e.scene.fluid.rest_density);
      }
      INFO("max density ratio " << max_ratio);
      INFO(e.name << ": " << steps << " steps to t = " << t);
      CHECK(worst == 0);
      // Spikes, cliffs and pits at any speed here stay sane: finite, below the speed limit, the
      // density within [min_density_ratio, kMaxDensityRatio] rho_0 (measured peaks: 1.3 to 1.6, the
      // 30 m/s drop onto spikes 3.35).
      INFO(blew_up.value_or(""));
      CHECK_FALSE(blew_up.has_value());
      // And the liquid did reach the terrain.
      const StatsRow row = compute_stats(cpu.snapshot(), e.scene.particle_mass(), 0, t, 0, &plan.terrain);
      CHECK(row.min_clearance < 0.02);
      CHECK(row.penetrations == 0);
    }
  }
}

namespace {

// The terrain's block on Vulkan for its duration or `max_steps`, counting the particles below the
// map every 10 steps and at the end; the last state, its steps and time.
struct VulkanLanding {
  std::uint64_t worst = 0;
  int steps = 0;
  double t = 0.0;
  Snapshot end;
};
VulkanLanding land_on_vulkan(const Extreme& e, int max_steps) {
  const auto ps = seeded(e);
  const Plan plan = build_plan(e.scene, static_cast<std::uint32_t>(ps.size()));
  REQUIRE(plan.has_dfsph() == (e.scene.fluid.solver == Solver::Dfsph));
  auto vk = validated_vulkan(plan);
  vk->set_state(initial_state(ps));
  VulkanLanding r;
  while (r.t < e.duration && r.steps < max_steps) {
    r.t += vk->step().dt;
    if (++r.steps % 10 == 0) r.worst = std::max(r.worst, below(plan.terrain, vk->snapshot().particles, 1e-6));
  }
  r.end = vk->snapshot();
  r.worst = std::max(r.worst, below(plan.terrain, r.end.particles, 1e-6));
  require_no_validation_messages(*vk);
  return r;
}

}  // namespace

TEST_CASE("no particle ends below extreme terrain on Vulkan", "[collision][vulkan]") {
  for (const Extreme& e : extreme_terrains()) {
    SECTION(e.name) {
      // At most 2,500 steps here (the CPU's test takes up to 5,000): the landing, the splash and
      // the spreading, where penetrations happen, are within them.
      const VulkanLanding r = land_on_vulkan(e, 2500);
      INFO(e.name << ": " << r.steps << " steps to t = " << r.t);
      CHECK(r.worst == 0);
    }
  }
}

TEST_CASE("no particle ends below extreme terrain on Vulkan with DFSPH", "[collision][vulkan][dfsph]") {
  // DFSPH at its CFL factor 0.5 and its step's own bounds (the force bound from rest, the CFL
  // once the block falls): its steps are larger than WCSPH's and its pressure solve is another
  // set of passes, so the collision pass after it sees other displacements. At most 900 steps:
  // the 30 m/s drop lands within 600 at the CFL's 0.12 ms, the block on the 80-degree slope by
  // t = 0.5 s.
  for (Extreme e : extreme_terrains()) {
    e.scene.fluid.solver = Solver::Dfsph, e.scene.time.cfl = 0.5;
    validate_scene(e.scene);
    SECTION(e.name) {
      const VulkanLanding r = land_on_vulkan(e, 900);
      INFO(e.name << ": " << r.steps << " steps to t = " << r.t);
      CHECK(r.worst == 0);
      // It landed and stayed sane (the runner's blow-up check on the last state).
      const std::optional<std::string> blew_up = find_blow_up(r.end, e.scene);
      INFO(blew_up.value_or(""));
      CHECK_FALSE(blew_up.has_value());
      const HeightField terrain = build_height_field(e.scene);
      CHECK(compute_stats(r.end, e.scene.particle_mass(), 0, r.t, 0, &terrain).min_clearance < 0.02);
    }
  }
}

namespace {

// A base plane at 0.1 m with a 1 cm thin wall of 0.1 m at x = 0.2: Fig. 1 (centre) of the paper.
Scene ridge_scene() {
  auto up = shape(ShapeType::Step), down = shape(ShapeType::Step);
  up.point = {0.2, 0.0}, up.height = 0.1;
  down.point = {0.21, 0.0}, down.height = -0.1;
  return terrain_scene({plane(0.1), up, down}, {240, 120});
}

}  // namespace

TEST_CASE("a grazing path across a thin ridge stops at the first crossing", "[collision]") {
  const Scene scene = ridge_scene();
  const Plan plan = build_plan(scene, 1);
  const HeightField& f = plan.terrain;
  const double tau = f.texel().x;
  // Descending gently: into the ridge at x = 0.2, out of it at 0.21, above the base again, and
  // below it only near B (x = 0.314).
  const glm::dvec3 a(0.1, 0.16, 0.15), b(0.35, 0.09, 0.15);
  REQUIRE(terrain_clearance(f, a) > 0.0);
  REQUIRE(terrain_clearance(f, b) < 0.0);
  const glm::dvec3 c = find_crossing(f, a, b, kTerrainStepTexels * tau, kTerrainToleranceTexels * tau);
  CHECK(std::abs(c.x - 0.2) < 2.0 * tau);
  // Plain bisection: the midpoint (x = 0.225) is above the base plane, so it converges on the
  // last crossing instead, past the ridge.
  const glm::dvec3 wrong = bisect_crossing(f, a, b, kTerrainToleranceTexels * tau);
  CHECK(wrong.x > 0.3);

  // The pass itself, on both backends: the particle ends in front of the ridge, not behind it.
  State s = initial_state({{b, 0, {5.0, -1.4, 0.0}}});
  s.sorted = {{a, 0, {5.0, -1.4, 0.0}}};
  CpuBackend cpu(plan);
  auto vk = validated_vulkan(plan);
  const std::size_t pass = plan.pass_index("terrain_collision");
  for (Backend* be : {static_cast<Backend*>(&cpu), static_cast<Backend*>(vk.get())}) {
    be->set_state(s);
    be->run_passes(pass, pass + 1);
    const Particle p = be->get_state().particles[0];
    INFO(be->name() << ": ends at x = " << p.position.x);
    CHECK(p.position.x < 0.2 + 2.0 * tau);
    CHECK(terrain_clearance(f, p.position) >= -1e-6);
  }
  require_no_validation_messages(*vk);
}

TEST_CASE("the collision coefficient: c = 2 keeps the speed, c = 1 the tangential velocity", "[collision]") {
  auto slope = shape(ShapeType::Slope);
  slope.angle_deg = 30.0;
  slope.point = {0.0, 0.0};
  slope.direction = {1.0, 0.0};
  Scene scene = terrain_scene({plane(0.1), slope}, {240, 120});
  const Plan plan = build_plan(scene, 1);
  const HeightField& f = plan.terrain;
  const double tau = f.texel().x;
  const glm::dvec3 n = glm::normalize(glm::dvec3(-std::tan(glm::radians(30.0)), 1.0, 0.0));
  const glm::dvec3 v(1.0, -2.0, 0.5);
  const glm::dvec3 a(0.3, 0.1 + 0.3 * std::tan(glm::radians(30.0)) + 0.01, 0.15), b = a + 0.01 * v;
  const auto bounce = [&](double c) {
    TerrainCollision k{kTerrainStepTexels * tau, kTerrainToleranceTexels * tau, plan.params.terrain_eps, c,
                       scene.domain};
    Particle p{b, 0, v};
    REQUIRE(collide_with_terrain(f, k, a, p));
    CHECK(terrain_clearance(f, p.position) >= 0.0);
    return p.velocity;
  };
  // The map stores float heights: its central-difference normals carry a relative error of
  // ~6e-8 * 0.3 m / (2 texels) = 4e-6, so velocities agree with the analytic plane to 1e-5.
  const glm::dvec3 v2 = bounce(2.0), v1 = bounce(1.0);
  CHECK(glm::length(v2) == Approx(glm::length(v)).epsilon(1e-9));  // exact for any unit normal
  CHECK(glm::dot(v2, n) == Approx(-glm::dot(v, n)).epsilon(1e-5));
  CHECK(std::abs(glm::dot(v1, n)) < 1e-5 * glm::length(v));
  const glm::dvec3 tangential = v - glm::dot(v, n) * n;
  CHECK(glm::length(v1 - tangential) < 1e-5 * glm::length(v));
  double last = glm::length(v1);
  for (double c : {1.25, 1.5, 1.75, 2.0}) {
    const double speed = glm::length(bounce(c));
    CHECK(speed > last);  // the energy lost falls monotonically from c = 1 to none at c = 2
    last = speed;
  }
}

TEST_CASE("terrain collision on Vulkan matches the CPU reference on a mid-run state", "[collision][vulkan]") {
  const Extreme e = extreme_terrains()[2];  // high-frequency noise: many collisions per step
  const auto ps = seeded(e);
  const Plan plan = build_plan(e.scene, static_cast<std::uint32_t>(ps.size()));
  CpuBackend cpu(plan);
  cpu.set_state(initial_state(ps));
  double t = 0.0;
  while (t < 0.35) t += cpu.step().dt;  // the block has landed and is splashing
  State input = cpu.get_state();
  // Re-run the step's last passes from the state before the collision: the integrated and
  // wall-checked positions of the next step.
  const std::size_t pass = plan.pass_index("terrain_collision");
  cpu.set_state(input);
  cpu.run_passes(0, pass);
  input = cpu.get_state();
  auto vk = validated_vulkan(plan);
  cpu.set_state(input);
  vk->set_state(input);
  cpu.run_passes(pass, pass + 1);
  vk->run_passes(pass, pass + 1);
  const State ref = cpu.get_state(), got = vk->get_state();
  std::size_t collided = 0;
  for (std::size_t i = 0; i < ref.particles.size(); ++i)
    collided += ref.particles[i].position != input.particles[i].position;
  INFO(collided << " of " << ref.particles.size() << " particles collided in this step");
  CHECK(collided > 10);
  // Float heights and positions: the crossing moves by the float rounding of the search
  // (1e-7 m) amplified where the map is steep; positions within 1e-5 m, velocities within 1e-4
  // of the largest speed, except particles whose search took a different branch at a sample
  // within rounding of the surface, allowed up to 1%.
  std::size_t far = 0;
  double vmax = 0.0;
  for (const auto& p : ref.particles) vmax = std::max(vmax, glm::length(p.velocity));
  for (std::size_t i = 0; i < ref.particles.size(); ++i) {
    const bool close = glm::length(ref.particles[i].position - got.particles[i].position) <= 1e-5 &&
                       glm::length(ref.particles[i].velocity - got.particles[i].velocity) <= 1e-4 * vmax;
    far += !close;
  }
  INFO(far << " particles differ beyond the tolerance");
  CHECK(far <= ref.particles.size() / 100);
  CHECK(below(plan.terrain, got.particles, 1e-6) == 0);

  // Density and forces over the terrain (with the ground's boundary samples) on the same state,
  // with test_vulkan.cpp's tolerances.
  REQUIRE(plan.boundary.terrain > 0);
  State before = cpu.get_state();
  for (const char* name : {"density", "forces"}) {
    const std::size_t i = plan.pass_index(name);
    cpu.set_state(before);
    cpu.run_passes(0, i);
    const State in = cpu.get_state();
    vk->set_state(in);
    cpu.run_passes(i, i + 1);
    vk->run_passes(i, i + 1);
    for (const FieldDiff& d : diff_pass_outputs(plan.passes[i], cpu.get_state(), vk->get_state())) {
      INFO(name << ", " << d.field << ": max |diff| " << d.max_abs << ", scale " << d.scale);
      if (d.field == "density") CHECK(d.max_abs <= 1e-5 * e.scene.fluid.rest_density);
      if (d.field == "pressure") CHECK(d.max_abs <= 1e-5 * e.scene.fluid.stiffness * e.scene.fluid.rest_density);
      if (d.field == "accel") CHECK(d.max_abs <= 1e-4 * d.scale);
    }
  }
  require_no_validation_messages(*vk);
}

TEST_CASE("liquid resting on the terrain starts at rest density there too", "[collision][walls]") {
  // A block seeded flush on a flat map at 0.1 m: the ground's share makes up for the missing
  // neighbours below, as the box walls' does at their faces.
  Scene s = terrain_scene({plane(0.1)}, {60, 30}, 1.0, 0.1);
  const auto ps = seed_particles(s);
  const Plan plan = build_plan(s, static_cast<std::uint32_t>(ps.size()));
  CpuBackend cpu(plan);
  cpu.set_state(initial_state(ps));
  cpu.run_passes(0, plan.pass_index("density") + 1);
  const State st = cpu.get_state();
  double worst = 0.0;
  for (std::size_t i = 0; i < st.sorted.size(); ++i) {
    const glm::dvec3 x = st.sorted[i].position;
    const bool bottom = x.y<0.1 + s.h(), interior_xz = x.x> 0.1 + s.h() && x.x < 0.5 - s.h() && x.z > 0.05 + s.h() &&
                        x.z < 0.25 - s.h();
    if (bottom && interior_xz) worst = std::max(worst, std::abs(st.density[i] / s.fluid.rest_density - 1.0));
  }
  INFO("largest density error next to the ground: " << worst);
  CHECK(worst < 0.005);
}

TEST_CASE("a terrain that rises through the top of the domain is an error", "[collision]") {
  Scene s = terrain_scene({plane(0.1)}, {16, 8});
  s.terrain.shapes[0].height = 1.2;  // the domain is 1 m high
  REQUIRE_THROWS_WITH(build_plan(s, 1), Catch::Contains("terrain") && Catch::Contains("domain.max.y"));
}

TEST_CASE("the terrain's textures are sampled as the reference samples its maps, on tiny maps",
          "[collision][terrain][vulkan]") {
  for (const glm::uvec2 size : tiny_map_sizes()) {
    SECTION(std::to_string(size.x) + " x " + std::to_string(size.y) + " texels") {
      const TinyMapRun run = tiny_map_run(size);
      auto vk = validated_vulkan(run.plan);
      check_tiny_map(*vk, run);
      require_no_validation_messages(*vk);
    }
  }
}
