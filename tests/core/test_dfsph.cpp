// test_dfsph.cpp - the DFSPH solver (scene.h, Solver::Dfsph; docs/method.md, "DFSPH"): its scene
// fields, its passes and buffers (none of them in a WCSPH plan), and its physics on the CPU
// reference: a still tank kept at rest at rho_0 by its solves.
#include "fluid/cpu_backend.h"
#include "fluid/plan.h"
#include "fluid/policy.h"
#include "fluid/scene.h"
#include "test_util.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <string>

using namespace fluid;
using Catch::Matchers::Contains;
using json = nlohmann::json;

namespace {

json tank_json() {
  return json::parse(R"({
    "domain": {"min": [0, 0, 0], "max": [0.3, 0.4, 0.2]},
    "fluid": {"spacing": 0.02, "solver": "dfsph"},
    "blocks": [{"min": [0, 0, 0], "max": [0.3, 0.2, 0.2]}],
    "time": {"duration": 1}
  })");
}

Scene parse(const json& j) { return parse_scene(j.dump(), "tank.json"); }

bool has_pass(const Plan& plan, const std::string& name) {
  return std::any_of(plan.passes.begin(), plan.passes.end(), [&](const PassDesc& p) { return p.name == name; });
}
bool has_buffer(const Plan& plan, ResourceId id) {
  return std::any_of(plan.buffers.begin(), plan.buffers.end(), [&](const BufferDesc& b) { return b.id == id; });
}

}  // namespace

TEST_CASE("DFSPH: the solver's fields parse with their defaults and are checked by name", "[scene][dfsph]") {
  const Scene s = parse(tank_json());
  CHECK(s.fluid.solver == Solver::Dfsph);
  CHECK(s.fluid.density_error == 5e-4);
  CHECK(s.fluid.divergence_error == 1e-3);
  CHECK(s.fluid.min_iterations == 2);
  CHECK(s.fluid.max_iterations == 100);
  CHECK(s.fluid.xsph == 0.01);
  CHECK(build_plan(s, 1).params.xsph == Approx(0.01));
  json j = tank_json();
  j["fluid"]["density_error"] = 1e-4;
  j["fluid"]["max_iterations"] = 50;
  CHECK(parse(j).fluid.density_error == 1e-4);
  CHECK(parse(j).fluid.max_iterations == 50);
  const auto fails = [](const char* key, json value, const char* says) {
    json bad = tank_json();
    bad["fluid"][key] = value;
    INFO(key << " = " << value.dump());
    REQUIRE_THROWS_WITH(parse(bad), Contains(std::string("fluid.") + key) && Contains(says));
  };
  fails("solver", "pcisph", "\"dfsph\"");
  fails("density_error", 0.0, "[1e-6, 0.1]");
  fails("divergence_error", 0.5, "[1e-6, 0.1]");
  fails("max_iterations", 0, "[1, 1000]");
  fails("max_iterations", 2.5, "whole number");
  fails("min_iterations", -1, "[0, 1000]");
  fails("xsph", 0.6, "[0, 0.5]");
  json both = tank_json();
  both["fluid"]["min_iterations"] = 20;
  both["fluid"]["max_iterations"] = 10;
  REQUIRE_THROWS_WITH(parse(both), Contains("fluid.min_iterations") && Contains("max_iterations"));
  json paper = tank_json();
  paper["fluid"]["pressure_force"] = "paper";
  REQUIRE_THROWS_WITH(parse(paper), Contains("fluid.pressure_force") && Contains("dfsph"));
  json wcsph = tank_json();
  wcsph["fluid"].erase("solver");
  CHECK(parse(wcsph).fluid.solver == Solver::Wcsph);
  CHECK(build_plan(parse(wcsph), 1).params.xsph == 0.0f);  // WCSPH leaves XSPH out
  wcsph["fluid"]["xsph"] = 0.01;
  REQUIRE_THROWS_WITH(parse(wcsph), Contains("fluid.xsph") && Contains("artificial_viscosity"));
}

TEST_CASE("DFSPH: a WCSPH plan holds none of its passes and buffers; a DFSPH plan loops its solves", "[plan][dfsph]") {
  json j = tank_json();
  j["fluid"].erase("solver");
  const Scene w = parse(j);
  const Plan wp = build_plan(w, 100);
  CHECK(wp.loops.empty());
  CHECK(wp.step_sequence().size() == wp.passes.size());
  CHECK(has_pass(wp, "boundary_pressure"));
  CHECK(has_pass(wp, "integrate"));
  for (const char* name : {"dfsph_factor", "divergence_update", "density_init", "density_check", "dfsph_integrate"})
    CHECK_FALSE(has_pass(wp, name));
  for (ResourceId id : {ResourceId::DfsphFactor, ResourceId::DfsphKappa, ResourceId::DfsphWarm, ResourceId::Solve})
    CHECK_FALSE(has_buffer(wp, id));
  CHECK((wp.params.flags & FLUID_FLAG_DFSPH) == 0u);

  const Scene d = parse(tank_json());
  const Plan dp = build_plan(d, 100);
  CHECK((dp.params.flags & FLUID_FLAG_DFSPH) != 0u);
  CHECK_FALSE(has_pass(dp, "boundary_pressure"));
  CHECK_FALSE(has_pass(dp, "integrate"));
  std::vector<std::string> names;
  for (const PassDesc& p : dp.passes) names.push_back(p.name);
  const std::vector<std::string> expect = {"grid_clear",
                                           "grid_count",
                                           "scan_local",
                                           "scan_blocks",
                                           "scan_add",
                                           "grid_scatter",
                                           "grid_order",
                                           "density",
                                           "dfsph_factor",
                                           "divergence_boundary",
                                           "divergence_accel",
                                           "divergence_update",
                                           "divergence_check",
                                           "divergence_boundary_end",
                                           "divergence_apply",
                                           "forces",
                                           "timestep",
                                           "density_init",
                                           "density_boundary",
                                           "density_accel",
                                           "density_update",
                                           "density_check",
                                           "density_boundary_end",
                                           "dfsph_integrate",
                                           "wall_collision"};
  CHECK(names == expect);
  REQUIRE(dp.loops.size() == 2);
  CHECK(dp.loops[0].begin == dp.pass_index("divergence_boundary"));
  CHECK(dp.loops[0].end == dp.pass_index("divergence_boundary_end"));
  CHECK(dp.loops[1].count == 100);
  CHECK(dp.step_sequence().size() == dp.passes.size() + 2 * 99 * 4);
  CHECK(dp.passes[dp.pass_index("density_boundary")].domain == Domain::SolveCells);
  CHECK(dp.passes[dp.pass_index("divergence_update")].domain == Domain::SolveParticles);
  CHECK(dp.passes[dp.pass_index("density_check")].domain == Domain::SolveCheck);
  for (ResourceId id :
       {ResourceId::DfsphFactor, ResourceId::DfsphSource, ResourceId::DfsphKappa, ResourceId::DfsphAccel,
        ResourceId::DfsphVelocity, ResourceId::DfsphWarm, ResourceId::DfsphPartials, ResourceId::Solve})
    CHECK(has_buffer(dp, id));
  CHECK(dp.buffer(ResourceId::DfsphPartials).count == 1);  // ceil(100 / 128) groups
  CHECK(dp.buffer(ResourceId::Solve).indirect);
}

TEST_CASE("DFSPH: a still tank holds rho_0 and comes to rest on the CPU reference", "[cpu][dfsph][physics]") {
  // 0.3 x 0.2 x 0.2 m of water at rest in a box (1500 particles on the plain lattice), water's
  // viscosity, 2 s at the force bound (1.01 ms). Every step's density solve ends within its
  // tolerance before max_iterations, and the liquid comes to rest: the issue's target, kinetic
  // energy after 2 s below 1e-4 of the potential energy, with XSPH's smoothing (fluid.xsph 0.01;
  // no artificial viscosity: DFSPH has none). Without XSPH the particles' disorder keeps 7.7e-4
  // at 0.6 s; at 5 ms steps the boundaries of docs/method.md gave 1.1e-3 (the samples'
  // interpolated kappa, boundary_pressure.hlsl for DFSPH), 8.5e-3 (Akinci et al.'s kappa_i
  // alone) and growth without bound (kappa mirrored per pair).
  Scene s = parse(tank_json());
  s.fluid.viscosity = 1e-3;
  const auto seeded = seed_particles(s);
  const Plan plan = build_plan(s, static_cast<std::uint32_t>(seeded.size()));
  CpuBackend cpu(plan);
  cpu.set_state(initial_state(seeded));
  double pe = 0.0;
  for (const Particle& p : seeded) pe += s.particle_mass() * 9.81 * p.position.y;
  const auto kinetic = [&] {
    double ke = 0.0;
    for (const Particle& p : cpu.snapshot().particles) ke += 0.5 * s.particle_mass() * glm::dot(p.velocity, p.velocity);
    return ke;
  };
  double t = 0.0, ke_early = 0.0;
  while (t < 2.0) {
    const StepScalars st = cpu.step();
    t += st.dt;
    INFO("t = " << t << ": density error " << st.error_density << " after " << st.iterations_density
                << " iterations, divergence " << st.error_divergence);
    REQUIRE(st.iterations_density < s.fluid.max_iterations);
    REQUIRE(st.error_density <= s.fluid.density_error * 1.0001);
    if (ke_early == 0.0 && t >= 0.2) ke_early = kinetic();
  }
  const double ke = kinetic();
  double worst = 0.0;
  for (double rho : cpu.snapshot().density) worst = std::max(worst, rho / s.fluid.rest_density - 1.0);
  INFO("kinetic energy " << ke_early << " J at 0.2 s, " << ke << " J at 2 s, of a potential energy " << pe
                         << " J; worst compression " << worst);
  CHECK(ke_early < 2e-3 * pe);
  CHECK(ke < 1e-4 * pe);
  CHECK(worst < 0.01);
}

TEST_CASE(
    "DFSPH: each step's dt is the least of its bounds and names it: the force bound from rest, the CFL once the liquid "
    "runs",
    "[cpu][dfsph]") {
  // A 0.15 m column collapsing in a 0.4 m box (CPU reference), at a density tolerance eta of 0.2%.
  // From rest |a| = g and the force bound sqrt(eta l / |a|) binds (the CFL's speed, dt' g, is
  // small); once the front runs faster than 0.2 sqrt(l g / eta), 1.4 m/s, the CFL on |v| does. Every step's dt is the
  // least of the bounds, computed here from the step's own |v|max and |a|max, and dt_bound names it.
  Scene s = parse(json::parse(R"({
    "domain": {"min": [0, 0, 0], "max": [0.4, 0.2, 0.1]},
    "fluid": {"spacing": 0.01, "solver": "dfsph", "viscosity": 0.001, "density_error": 0.002},
    "blocks": [{"min": [0, 0, 0], "max": [0.1, 0.15, 0.1]}],
    "time": {"duration": 1, "cfl": 0.5}
  })"));
  const auto seeded = seed_particles(s);
  const Plan plan = build_plan(s, static_cast<std::uint32_t>(seeded.size()));
  CpuBackend cpu(plan);
  cpu.set_state(initial_state(seeded));
  const double l = s.fluid.spacing, eta = s.fluid.density_error;
  const double mu = s.fluid.viscosity, viscous = kViscLambda * s.h() * s.h() * s.fluid.rest_density / mu;
  double last = kDtMax, t = 0.0;
  bool force_bound = false, cfl_bound = false;
  while (t < 0.15) {
    const StepScalars st = cpu.step();
    t += st.dt;
    const double cfl = s.time.cfl * 0.4 * l / (st.max_speed + last * st.max_accel);
    const double force = std::sqrt(eta * l / st.max_accel);
    INFO("t = " << t << ": dt " << st.dt << " (" << dt_bound_name(st.dt_bound) << "), cfl " << cfl << ", force "
                << force << ", |v| " << st.max_speed << ", |a| " << st.max_accel);
    const double least = std::min({cfl, force, viscous, kDtMax});
    REQUIRE(st.dt == Approx(least).epsilon(1e-12));
    if (st.dt_bound == FLUID_DT_FORCE) {
      REQUIRE(st.dt == Approx(force).epsilon(1e-12));
      force_bound = true;
    }
    if (st.dt_bound == FLUID_DT_CFL) {
      REQUIRE(st.dt == Approx(cfl).epsilon(1e-12));
      cfl_bound = true;
    }
    REQUIRE((st.dt_bound == FLUID_DT_FORCE || st.dt_bound == FLUID_DT_CFL));
    if (t < 0.01) CHECK(st.dt_bound == FLUID_DT_FORCE);  // from rest: |a| = g
    last = st.dt;
  }
  CHECK(force_bound);
  CHECK(cfl_bound);
}

TEST_CASE("DFSPH: the step's bound at rest (dt_bounds) is the force bound, and is the first adaptive step",
          "[cpu][dfsph]") {
  // dt_bounds (policy.h) is what `fluidsim stability` and `fluidsim accuracy` scale; for DFSPH at
  // rest |v| = 0 (no CFL bound) and |a| = |g|, so the force bound sqrt(eta l / |g|) binds where the
  // viscosity is water's. At mu = 200 the viscous bound (0.4 ms) does.
  Scene s = parse(tank_json());
  s.fluid.viscosity = 1e-3;
  const DtBound b = dt_bounds(s);
  CHECK(std::isinf(b.cfl));
  CHECK(std::isinf(b.tension));
  CHECK(b.force == Approx(std::sqrt(s.fluid.density_error * s.fluid.spacing / 9.81)).epsilon(1e-12));
  CHECK(b.dt() == b.force);
  CHECK_THAT(b.term(), Contains("force"));
  const auto seeded = seed_particles(s);
  CpuBackend cpu(build_plan(s, static_cast<std::uint32_t>(seeded.size())));
  cpu.set_state(initial_state(seeded));
  const StepScalars first = cpu.step();
  CHECK(first.dt_bound == FLUID_DT_FORCE);
  CHECK(first.dt == Approx(b.dt()).epsilon(1e-9));

  s.fluid.viscosity = 200.0;
  const DtBound thick = dt_bounds(s);
  CHECK(thick.viscous == Approx(kViscLambda * s.h() * s.h() * s.fluid.rest_density / 200.0).epsilon(1e-12));
  CHECK(thick.dt() == thick.viscous);
  CHECK_THAT(thick.term(), Contains("viscous"));
}
