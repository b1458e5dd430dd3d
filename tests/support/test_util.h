// test_util.h - scenes and helpers shared by the tests.
#pragma once

#include "fluid/cpu_backend.h"
#include "fluid/plan.h"
#include "fluid/policy.h"
#include "fluid/scene.h"

#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

namespace fluid::test {

// A small dam break: a 0.3 x 0.4 x 0.2 m column of 3000 particles in a 0.8 x 0.6 x 0.2 m box.
inline Scene small_dam_break() {
  Scene s;
  s.name = "small_dam_break";
  s.domain = {{0.0, 0.0, 0.0}, {0.8, 0.6, 0.2}};
  s.fluid.spacing = 0.02;
  s.fluid.stiffness = 1000.0;
  s.fluid.viscosity = 0.2;
  s.blocks = {{{0.0, 0.0, 0.0}, {0.3, 0.4, 0.2}}};
  s.time.duration = 1.0;
  s.time.dt = 2.5e-4;  // fixed, so that both backends take the same steps
  s.output.every = 0.01;
  validate_scene(s);
  return s;
}

// small_dam_break on the DFSPH solver (scene.h, Solver::Dfsph), adaptive step (the solver's
// CFL on |v|), SPlisHSPlasH's CFL factor 0.5.
inline Scene small_dam_break_dfsph() {
  Scene s = small_dam_break();
  s.name = "small_dam_break_dfsph";
  s.fluid.solver = Solver::Dfsph;
  s.time.dt.reset();
  s.time.cfl = 0.5;
  validate_scene(s);
  return s;
}

// A unit box with h = 0.1 and cells of exactly 0.1, for hand-placed particles.
inline Scene unit_box_scene() {
  Scene s;
  s.name = "unit_box";
  s.domain = {{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}};
  s.fluid.spacing = 0.05;
  s.blocks = {{{0.4, 0.4, 0.4}, {0.6, 0.6, 0.6}}};
  s.time.dt = 1e-4;
  validate_scene(s);
  return s;
}

inline std::vector<Particle> with_ids(std::vector<glm::dvec3> xs) {
  std::vector<Particle> ps;
  for (std::size_t i = 0; i < xs.size(); ++i) ps.push_back({xs[i], static_cast<std::uint32_t>(i), glm::dvec3(0.0)});
  return ps;
}

// Runs the CPU reference `steps` steps from the scene's seeded particles.
inline State cpu_state_after(const Scene& scene, int steps) {
  const auto particles = seed_particles(scene);
  CpuBackend cpu(build_plan(scene, static_cast<std::uint32_t>(particles.size())));
  cpu.set_state(initial_state(particles));
  for (int i = 0; i < steps; ++i) cpu.step();
  return cpu.get_state();
}

// How many particles of `a` differ from `b`'s in a bit of their position or velocity (the same
// count of particles, in the same order).
inline std::size_t particles_differing_in_bits(const std::vector<Particle>& a, const std::vector<Particle>& b) {
  REQUIRE(a.size() == b.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(&a[i].position, &b[i].position, sizeof(glm::dvec3)) != 0 ||
        std::memcmp(&a[i].velocity, &b[i].velocity, sizeof(glm::dvec3)) != 0)
      ++differing;
  return differing;
}

}  // namespace fluid::test
