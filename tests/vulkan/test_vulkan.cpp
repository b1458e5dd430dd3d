// Vulkan against the double-precision CPU reference: every pass on the same real mid-run state,
// and whole runs. The validation layer is on throughout and must print nothing.
#include "fluid/compare.h"
#include "fluid/policy.h"
#include "pass_check.h"
#include "test_util.h"
#include "vk_util.h"

#include <glm/geometric.hpp>

#include <cmath>
#include <map>

using namespace fluid;
using namespace fluid::test;

namespace {

// Every pass of the step once on the CPU and on Vulkan from the same state (each pass fed the
// reference's output of the one before); the differences.
std::vector<Figure> compare_every_pass(const Scene& scene, const Plan& plan, State input) {
  std::vector<Figure> figures;
  CpuBackend cpu(plan);
  auto vk = validated_vulkan(plan);
  for (std::size_t i = 0; i < plan.passes.size(); ++i) {
    const PassDesc& pass = plan.passes[i];
    cpu.set_state(input);
    vk->set_state(input);
    cpu.run_passes(i, i + 1);
    vk->run_passes(i, i + 1);
    const State ref = cpu.get_state();
    check_pass(scene, plan, pass, input, ref, vk->get_state(), "cpu", &figures);
    input = ref;
  }
  require_no_validation_messages(*vk);
  return figures;
}

// The same, `steps` CPU steps into the scene.
void compare_every_pass(const Scene& scene, int steps) {
  State input = cpu_state_after(scene, steps);
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(input.particles.size()));
  compare_every_pass(scene, plan, std::move(input));
}

}  // namespace

TEST_CASE("every pass on Vulkan matches the CPU reference on a mid-run state", "[vulkan][passes]") {
  // 300 steps of real physics (gravity, pressure, viscosity, wall collisions): a collapsing
  // column with a surge along the floor.
  compare_every_pass(small_dam_break(), 300);
}

TEST_CASE("every pass on Vulkan matches the CPU reference over rough terrain", "[vulkan][passes][terrain]") {
  for (const PressureForce force : {PressureForce::Conservative, PressureForce::Paper}) {
    DYNAMIC_SECTION(pressure_force_name(force)) {
      const TerrainSplash t = rough_ground_splash(force);
      report_figures(std::string("rough ground after 240 steps, every pass once, ") + pressure_force_name(force),
                     compare_every_pass(t.scene, t.plan, t.state));
    }
  }
}

TEST_CASE("the paper's pressure force (eq. 11, poly6 density) on Vulkan matches the CPU on every pass",
          "[vulkan][passes]") {
  Scene scene = small_dam_break();
  scene.fluid.pressure_force = PressureForce::Paper;
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(seed_particles(scene).size()));
  CHECK((plan.params.flags & FLUID_FLAG_PAPER_PRESSURE) != 0u);
  compare_every_pass(scene, 300);
}

TEST_CASE("surface tension with adhesion and the boundary's friction on Vulkan match the CPU on every pass",
          "[vulkan][passes]") {
  Scene scene = small_dam_break();
  scene.fluid.surface_tension = 0.5;
  scene.boundary.adhesion = 0.5;
  scene.boundary.viscosity = 0.2;
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(seed_particles(scene).size()));
  CHECK(plan.passes[plan.pass_index("forces")].shader == ShaderId::ForcesTension);
  CHECK(plan.pass_index("particle_normals") == plan.pass_index("density") + 1);
  CHECK(plan.pass_index("boundary_pressure") == plan.pass_index("forces") - 1);
  compare_every_pass(scene, 200);
}

TEST_CASE("DFSPH: every pass on Vulkan matches the CPU reference, the solves' loops included",
          "[vulkan][passes][dfsph]") {
  // 40 DFSPH steps (0.05 s: the column has started to collapse; both solves iterate). Every
  // pass once, the loops' bodies too, from the state the reference left (its solve's dispatch
  // included, so that the loop's passes run).
  for (const bool tension : {false, true}) {
    DYNAMIC_SECTION((tension ? "with surface tension, adhesion and friction" : "plain")) {
      Scene scene = small_dam_break_dfsph();
      if (tension) scene.fluid.surface_tension = 0.5, scene.boundary.adhesion = 0.5, scene.boundary.viscosity = 0.2;
      const State input = cpu_state_after(scene, 40);
      const Plan plan = build_plan(scene, static_cast<std::uint32_t>(input.particles.size()));
      REQUIRE(plan.loops.size() == 2);
      CHECK(plan.passes[plan.pass_index("forces")].shader ==
            (tension ? ShaderId::ForcesDfsphTension : ShaderId::ForcesDfsph));
      report_figures(
          std::string("DFSPH small dam break after 40 steps, every pass once") + (tension ? ", tension" : ""),
          compare_every_pass(scene, plan, input));
    }
  }
}

TEST_CASE("DFSPH: a run on Vulkan follows the CPU reference's, step for step", "[vulkan][run][dfsph]") {
  // The device's checks end each solve; Vulkan submits the recorded iterations in segments and
  // more while a solve goes on (vulkan_backend.cpp): the same iterations as the reference's
  // unrolled loops, the same dt, and the liquid within float rounding's drift.
  const Scene scene = small_dam_break_dfsph();
  const auto seeded = seed_particles(scene);
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(seeded.size()));
  CpuBackend cpu(plan);
  auto vk = validated_vulkan(plan);
  cpu.set_state(initial_state(seeded));
  vk->set_state(initial_state(seeded));
  std::uint32_t most = 0, sum_a = 0, sum_b = 0;
  for (int step = 1; step <= 120; ++step) {
    const StepScalars a = cpu.step(), b = vk->step();
    INFO("step " << step << ": dt " << a.dt << " / " << b.dt << ", iterations " << a.iterations_divergence << "+"
                 << a.iterations_density << " / " << b.iterations_divergence << "+" << b.iterations_density);
    // (the CFL step follows the fastest particle, whose float and double paths drift apart: 2.1%
    // at step 120, where the two density solves stopped an iteration apart)
    REQUIRE(b.dt == Approx(a.dt).epsilon(0.03));
    REQUIRE(a.iterations_density >= scene.fluid.min_iterations);
    REQUIRE(b.iterations_density >= scene.fluid.min_iterations);
    CHECK(b.error_density <= scene.fluid.density_error * 1.0001);
    // An error within rounding of the tolerance may stop one backend an iteration before the other.
    sum_a += a.iterations_density + a.iterations_divergence, sum_b += b.iterations_density + b.iterations_divergence;
    most = std::max(most, b.iterations_density);
  }
  INFO("iterations in all: " << sum_a << " (cpu), " << sum_b << " (vulkan)");
  CHECK(std::abs(static_cast<double>(sum_a) - sum_b) <= 0.1 * sum_a);
  const ParticleSummary a = summarise_particles(cpu.snapshot().particles, scene.particle_mass());
  const ParticleSummary b = summarise_particles(vk->snapshot().particles, scene.particle_mass());
  INFO("kinetic energy " << a.kinetic << " (cpu) vs " << b.kinetic << " (vulkan), most density iterations " << most);
  REQUIRE(a.kinetic > 0.0);
  CHECK(std::abs(a.kinetic - b.kinetic) <= 0.01 * a.kinetic);
  CHECK(glm::length(a.com - b.com) <= 1e-3);
  const auto t = vk->pass_timings();
  CHECK(t[plan.pass_index("density_update")].runs == 120);  // counted once a step, whatever the iterations
  require_no_validation_messages(*vk);
}

TEST_CASE("without viscosity the plan leaves the term out, and Vulkan still matches the CPU", "[vulkan][passes]") {
  Scene scene = small_dam_break();
  const auto n = static_cast<std::uint32_t>(seed_particles(scene).size());
  CHECK(build_plan(scene, n).passes[build_plan(scene, n).pass_index("forces")].shader == ShaderId::Forces);
  scene.fluid.viscosity = 0.0;
  const Plan plan = build_plan(scene, n);
  CHECK(plan.passes[plan.pass_index("forces")].shader == ShaderId::ForcesInviscid);
  compare_every_pass(scene, 300);
}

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
    const ParticleSummary a = summarise_particles(cpu.snapshot().particles, scene.particle_mass());
    const ParticleSummary b = summarise_particles(vk->snapshot().particles, scene.particle_mass());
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
