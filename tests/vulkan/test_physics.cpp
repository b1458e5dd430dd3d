// Physics of the reference and of Vulkan: momentum conservation of the symmetric forces, and the
// dam break's basic behaviour.
#include "fluid/compare.h"
#include "fluid/policy.h"
#include "test_util.h"
#include "vk_util.h"

#include <glm/geometric.hpp>

using namespace fluid;
using namespace fluid::test;

namespace {

// A jittered, compressed blob far from every wall, gravity off: pressure and viscosity are the
// only forces, and both are pairwise antisymmetric in m a_i (eqs. 11 and 14 divided by rho_i).
Scene free_space_scene() {
  Scene s;
  s.name = "free_space";
  s.domain = {{-1.0, -1.0, -1.0}, {1.0, 1.0, 1.0}};
  s.gravity = glm::dvec3(0.0);
  s.fluid.spacing = 0.02;
  s.fluid.viscosity = 1.0;
  s.fluid.clamp_negative_pressure = false;  // eq. (12) as it stands: both signs of pressure
  s.blocks = {{{-0.1, -0.1, -0.1}, {0.1, 0.1, 0.1}}};
  s.time.dt = 1e-4;
  validate_scene(s);
  return s;
}

std::vector<Particle> jittered(const Scene& s) {
  auto ps = seed_particles(s);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (auto& p : ps) {
    p.position = 0.9 * p.position + s.fluid.spacing * glm::dvec3(u(rng), u(rng), u(rng));
    p.velocity = glm::dvec3(u(rng), u(rng), u(rng));
  }
  return ps;
}

// |sum m a| against sum m |a|, after the density and forces passes.
double momentum_residual(Backend& b, const std::vector<Particle>& ps) {
  b.set_state(initial_state(ps));
  b.run_passes(0, b.plan().pass_index("forces") + 1);
  const State s = b.get_state();
  glm::dvec3 sum(0.0);
  double norm = 0.0;
  for (const auto& a : s.accel) sum += a, norm += glm::length(a);
  return glm::length(sum) / norm;
}

}  // namespace

TEST_CASE("symmetric forces conserve momentum in free space", "[physics]") {
  const Scene scene = free_space_scene();
  const auto ps = jittered(scene);
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(ps.size()));
  CpuBackend cpu(plan);
  // Double: only summation rounding is left.
  CHECK(momentum_residual(cpu, ps) < 1e-12);

  // And over 200 steps the total momentum stays at its start value (zero mean velocity would
  // be the same test; here it is whatever the jitter gave).
  cpu.set_state(initial_state(ps));
  glm::dvec3 p0(0.0);
  double scale = 0.0;
  for (const auto& p : ps) p0 += p.velocity, scale += glm::length(p.velocity);
  for (int i = 0; i < 200; ++i) cpu.step();
  glm::dvec3 p1(0.0);
  for (const auto& p : cpu.snapshot().particles) p1 += p.velocity;
  CHECK(glm::length(p1 - p0) < 1e-10 * scale);
}

TEST_CASE("symmetric forces conserve momentum in free space on Vulkan", "[physics][vulkan]") {
  const Scene scene = free_space_scene();
  const auto ps = jittered(scene);
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(ps.size()));
  auto vk = validated_vulkan(plan);
  // Float: each pair's terms are computed twice, in different orders, so they cancel only to
  // float rounding: 1e-5 of the total magnitude.
  CHECK(momentum_residual(*vk, ps) < 1e-5);
  require_no_validation_messages(*vk);
}

TEST_CASE("the dam break collapses and stays in the box", "[physics]") {
  const Scene scene = small_dam_break();
  const auto seeded = seed_particles(scene);
  CpuBackend cpu(build_plan(scene, static_cast<std::uint32_t>(seeded.size())));
  cpu.set_state(initial_state(seeded));
  double com_y0 = 0.0;
  for (const auto& p : seeded) com_y0 += p.position.y / static_cast<double>(seeded.size());
  for (int i = 0; i < 800; ++i) cpu.step();  // 0.2 s
  const auto ps = cpu.snapshot().particles;
  double max_x = 0.0, com_y = 0.0;
  for (const auto& p : ps) {
    // The wall pass clamps positions into the box, so this catches non-finite ones.
    for (int a = 0; a < 3; ++a) {
      REQUIRE(p.position[a] >= scene.domain.min[a]);
      REQUIRE(p.position[a] <= scene.domain.max[a]);
    }
    max_x = std::max(max_x, p.position.x);
    com_y += p.position.y / static_cast<double>(ps.size());
  }
  // The front has moved out from x = 0.3 and the centre of mass has come down.
  CHECK(max_x > 0.45);
  CHECK(com_y < com_y0 - 0.02);
  INFO("front " << max_x << " m, centre of mass height " << com_y0 << " -> " << com_y << " m");
}
