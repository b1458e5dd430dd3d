// Vulkan against the double-precision CPU reference: every pass on the same real mid-run state,
// and whole runs. The validation layer is on throughout and must print nothing.
#include "fluid/compare.h"
#include "test_util.h"
#include "vk_util.h"

#include <glm/geometric.hpp>

#include <cmath>
#include <map>

using namespace fluid;
using namespace fluid::test;

namespace {

// Tolerances, relative to the field's scale (the largest |reference| value) unless noted. The
// device works in float (eps = 6e-8) on inputs rounded from double:
//  - grid, scan and scatter passes are integer bookkeeping or copies: exact, except positions,
//    which are the float rounding of the reference (<= 1 ulp, 1e-7 relative);
//  - density sums ~30-60 poly6 terms of float products: rounding a few 1e-7 relative, and the
//    position rounding (3e-8 m at 0.5 m, 1e-6 of h) moves each term by ~6 dx/h: bound 1e-5 rho_0
//    (measured: 6e-7 rho_0);
//  - pressure = k (rho - rho_0): the density bound times k, so |dp| <= 1e-5 k rho_0;
//  - forces: sums of pressure terms of both signs that partly cancel, each carrying the
//    density/pressure rounding above: 1e-4 of the largest |a| (measured: 1.2e-6);
//  - time step: formulas of float maxima, 1e-5; integration and walls: float rounding of
//    x + v dt, 1e-6 relative. The wall test is a branch: a particle within rounding of a wall
//    can be reflected on one backend and not on the other; such particles are checked apart.
const std::map<std::string, double> kTolerance = {
    {"sorted.position", 1e-7}, {"sorted.velocity", 1e-7},   {"particles.position", 1e-6},
    {"particles.velocity", 1e-6}, {"accel", 1e-4},          {"step.max_speed", 1e-6},
    {"step.max_accel", 1e-4},  {"step.dt", 1e-5},
};

}  // namespace

TEST_CASE("every pass on Vulkan matches the CPU reference on a mid-run state", "[vulkan][passes]") {
  const Scene scene = small_dam_break();
  // 300 steps of real physics (gravity, pressure, viscosity, wall collisions): a collapsing
  // column with a surge along the floor.
  State input = cpu_state_after(scene, 300);
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(input.particles.size()));
  CpuBackend cpu(plan);
  auto vk = validated_vulkan(plan);

  for (std::size_t i = 0; i < plan.passes.size(); ++i) {
    const PassDesc& pass = plan.passes[i];
    cpu.set_state(input);
    vk->set_state(input);
    cpu.run_passes(i, i + 1);
    vk->run_passes(i, i + 1);
    State ref = cpu.get_state(), got = vk->get_state();
    if (pass.shader == ShaderId::WallCollision) {
      // Particles that the two backends put on different sides of a wall must lie within float
      // rounding (1e-6 m) of it; they are then left out of the comparison below.
      std::size_t ambiguous = 0;
      for (std::size_t p = 0; p < ref.particles.size(); ++p) {
        const glm::dvec3 dv = ref.particles[p].velocity - got.particles[p].velocity;
        if (glm::length(dv) <= 1e-6 * glm::length(ref.particles[p].velocity) + 1e-9) continue;
        const glm::dvec3 x = input.particles[p].position;
        double wall = 1e30;
        for (int a = 0; a < 3; ++a)
          wall = std::min({wall, std::abs(x[a] - scene.domain.min[a]), std::abs(x[a] - scene.domain.max[a])});
        INFO("particle " << p << " differs after the wall pass at " << wall << " m from a wall");
        CHECK(wall <= 1e-6);
        got.particles[p] = ref.particles[p];
        ++ambiguous;
      }
      // Particles resting on the floor sit exactly at it, so a few percent are ambiguous.
      CHECK(ambiguous <= ref.particles.size() / 10);
    }
    if (pass.shader == ShaderId::GridCount) {
      // The device bins float positions: a particle within float rounding (1e-6 m) of a cell
      // face may land in the neighbouring cell. Such particles are checked apart, then matched.
      std::size_t moved = 0;
      for (std::size_t p = 0; p < ref.cell_of.size(); ++p) {
        if (ref.cell_of[p] == got.cell_of[p]) continue;
        const glm::dvec3 c = (input.particles[p].position - plan.grid.origin) / plan.grid.cell_size;
        double face = 1e30;
        for (int a = 0; a < 3; ++a) face = std::min(face, std::abs(c[a] - std::round(c[a])) * plan.grid.cell_size);
        INFO("particle " << p << " binned differently at " << face << " m from a cell face");
        CHECK(face <= 1e-6);
        ++moved;
      }
      if (moved > 0) {
        got.cell_of = ref.cell_of, got.cell_count = ref.cell_count, got.rank = ref.rank;
      }
    }
    for (const FieldDiff& d : diff_pass_outputs(pass, ref, got)) {
      INFO("pass " << pass.name << ", field " << d.field << ": max |diff| " << d.max_abs << ", scale " << d.scale
                   << ", mismatches " << d.mismatches << " of " << d.count);
      CHECK(d.mismatches == 0);
      if (d.field == "density") {
        CHECK(d.max_abs <= 1e-5 * scene.fluid.rest_density);
      } else if (d.field == "pressure") {
        CHECK(d.max_abs <= 1e-5 * scene.fluid.stiffness * scene.fluid.rest_density);
      } else if (auto t = kTolerance.find(d.field); t != kTolerance.end()) {
        CHECK(d.max_abs <= t->second * d.scale);
      } else {
        CHECK(d.max_abs == 0.0);
      }
    }
    input = ref;  // the next pass's input is the reference's state after this one
  }
  require_no_validation_messages(*vk);
}

namespace {

struct Summary {
  double kinetic = 0.0;
  glm::dvec3 com{0.0}, lo{1e30}, hi{-1e30};
};

Summary summarise(const std::vector<Particle>& ps, double mass) {
  Summary s;
  for (const auto& p : ps) {
    s.kinetic += 0.5 * mass * glm::dot(p.velocity, p.velocity);
    s.com += p.position / static_cast<double>(ps.size());
    s.lo = glm::min(s.lo, p.position);
    s.hi = glm::max(s.hi, p.position);
  }
  return s;
}

}  // namespace

TEST_CASE("a 500-step dam break agrees between Vulkan and the CPU reference", "[vulkan][run]") {
  const Scene scene = small_dam_break();
  const auto seeded = seed_particles(scene);
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(seeded.size()));
  CpuBackend cpu(plan);
  auto vk = validated_vulkan(plan);
  cpu.set_state(initial_state(seeded));
  vk->set_state(initial_state(seeded));
  for (int step = 1; step <= 500; ++step) {
    cpu.step();
    vk->step();
    if (step % 100 != 0) continue;
    const Summary a = summarise(cpu.snapshot().particles, scene.particle_mass());
    const Summary b = summarise(vk->snapshot().particles, scene.particle_mass());
    INFO("step " << step << ": kinetic energy " << a.kinetic << " (cpu) vs " << b.kinetic << " (vulkan); "
                 << "centre of mass distance " << glm::length(a.com - b.com) << " m");
    // The flow is smooth over these 0.125 s (a collapsing column, the surge not yet at the far
    // wall), so float and double stay close: kinetic energy within 1%, the centre of mass within
    // 1e-4 m (0.25% of h) and the bounding box within h / 4.
    REQUIRE(a.kinetic > 0.0);
    CHECK(std::abs(a.kinetic - b.kinetic) <= 0.01 * a.kinetic);
    CHECK(glm::length(a.com - b.com) <= 1e-4);
    const double h = scene.h();
    for (int ax = 0; ax < 3; ++ax) {
      CHECK(std::abs(a.lo[ax] - b.lo[ax]) <= 0.25 * h);
      CHECK(std::abs(a.hi[ax] - b.hi[ax]) <= 0.25 * h);
    }
  }
  require_no_validation_messages(*vk);
}
