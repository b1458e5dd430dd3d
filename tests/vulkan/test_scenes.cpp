// The bundled terrain scenes on both backends, emitters, and the mesh world rendered on the GPU.
#include "backends.h"
#include "fluid/collision.h"
#include "fluid/compare.h"
#include "fluid/policy.h"
#include "fluid/vulkan_backend.h"
#include "fluid/emitters.h"
#include "fluid/outputs.h"
#include "test_util.h"
#include "vk_util.h"

#include <glm/geometric.hpp>

#include <cmath>

using namespace fluid;
using namespace fluid::test;

TEST_CASE("emitters release rate x time particles, spread along the stream", "[emitters]") {
  Scene s = load_scene(FLUID_SOURCE_DIR "/scenes/road_spill.json");
  const Emitter& e = s.emitters.at(0);
  EmitterSchedule sched(s, 0);
  CHECK(sched.total() == s.capacity());  // the scene has no blocks
  CHECK(sched.due(0.0).size() == 1);
  const auto batch = sched.due(0.01);
  CHECK(sched.released() == static_cast<std::uint64_t>(std::floor(0.01 * e.rate)) + 1);
  for (const auto& p : batch) {
    CHECK(glm::length(p.velocity - e.speed * e.direction) < 1e-12);
    // On the disc, carried along the stream by at most the 0.01 s since release.
    const glm::dvec3 r = p.position - e.position;
    const double along = glm::dot(r, e.direction);
    CHECK(along >= -1e-12);
    CHECK(along <= e.speed * 0.01 + 1e-12);
    CHECK(glm::length(r - along * e.direction) <= e.radius + 1e-9);
  }
  // Ids continue from the given first id, and the schedule stops at the scene's duration.
  std::uint64_t n = 1 + batch.size();
  n += sched.due(100.0).size();
  CHECK(n == sched.total());
  CHECK(sched.due(200.0).empty());
}

namespace {

struct RunResult {
  std::vector<Particle> particles;
  double kinetic = 0.0;
  glm::dvec3 com{0.0};
  std::uint64_t below = 0;
};

// The scene's first `seconds` with a fixed step on one backend, emitters included, on the
// height map the CPU builds (so both backends see the same world).
RunResult run(const std::string& backend, const Scene& scene, const HeightField& terrain, double seconds) {
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(scene.capacity()), terrain);
  auto b = make_backend(backend, plan, {true, -1});
  b->set_state(initial_state(seed_particles(scene)));
  EmitterSchedule sched(scene, static_cast<std::uint32_t>(seed_particles(scene).size()));
  const auto steps = static_cast<int>(std::llround(seconds / *scene.time.dt));
  for (int i = 0; i < steps; ++i) {
    b->emit(sched.due(i * *scene.time.dt));
    b->step();
  }
  RunResult r;
  r.particles = sort_by_id(b->snapshot().particles);
  for (const auto& p : r.particles) {
    r.kinetic += 0.5 * scene.particle_mass() * glm::dot(p.velocity, p.velocity);
    r.com += p.position / static_cast<double>(r.particles.size());
    r.below += terrain_clearance(plan.terrain, p.position) < -1e-6;
  }
  if (auto* vk = dynamic_cast<VulkanBackend*>(b.get())) require_no_validation_messages(*vk);
  return r;
}

}  // namespace

TEST_CASE("road_spill and waterfall agree between Vulkan and the CPU reference", "[scenes][vulkan]") {
  for (const char* name : {"road_spill", "waterfall"}) {
    SECTION(name) {
      Scene scene = load_scene(std::string(FLUID_SOURCE_DIR "/scenes/") + name + ".json");
      scene.time.dt = 2.5e-4;  // fixed, so that both take the same steps
      const HeightField terrain = terrain_for(scene, "cpu");
      // 0.3 s: the stream has reached the road / the boulders and spread on them.
      const RunResult a = run("cpu", scene, terrain, 0.3), b = run("vulkan", scene, terrain, 0.3);
      REQUIRE(a.particles.size() == b.particles.size());
      REQUIRE(a.particles.size() > 500);
      INFO(name << ": " << a.particles.size() << " particles; kinetic energy " << a.kinetic << " (cpu) vs " << b.kinetic
                << " (vulkan); centre of mass " << glm::length(a.com - b.com) << " m apart");
      CHECK(a.below == 0);
      CHECK(b.below == 0);
      // Splashing on rough ground is chaotic sooner than the dam break, so the bounds are wider
      // than test_vulkan.cpp's (every pass agrees within float rounding there). road_spill's
      // stream (viscosity 0.05, surface tension 3) splashes on the road within the 0.3 s:
      // measured 2.4% and 3.1 mm apart, bounds 5% and 6 mm. The waterfall's particles hit the
      // boulders' boundary samples at 3 m/s, where float and double part fastest: measured 3.6%
      // and 3.9 mm, bounds 15% and 8 mm.
      const bool waterfall = std::string(name) == "waterfall";
      CHECK(std::abs(a.kinetic - b.kinetic) <= (waterfall ? 0.15 : 0.05) * a.kinetic);
      CHECK(glm::length(a.com - b.com) <= (waterfall ? 8e-3 : 6e-3));
    }
  }
}

TEST_CASE("the waterfall's mesh rendered on the GPU matches the CPU rasteriser", "[scenes][vulkan]") {
  const Scene scene = load_scene(FLUID_SOURCE_DIR "/scenes/waterfall.json");
  const HeightField cpu = terrain_for(scene, "cpu"), gpu = terrain_for(scene, "vulkan", {true, -1});
  REQUIRE(cpu.nx == gpu.nx);
  REQUIRE(cpu.nz == gpu.nz);
  // Texels whose centre lies within float rounding of a triangle edge (the ledge's front edge,
  // the boulders' silhouettes) may be covered by one and not the other; elsewhere the heights
  // agree to float depth precision.
  std::size_t differ = 0;
  double worst_elsewhere = 0.0;
  for (std::size_t i = 0; i < cpu.height.size(); ++i) {
    const double d = std::abs(cpu.height[i] - gpu.height[i]);
    if (d > 1e-3) ++differ;
    else worst_elsewhere = std::max(worst_elsewhere, d);
  }
  INFO(differ << " of " << cpu.height.size() << " texels differ by more than 1 mm; elsewhere at most "
              << worst_elsewhere << " m");
  CHECK(differ <= cpu.height.size() / 100);
  CHECK(worst_elsewhere < 1e-4);
}
