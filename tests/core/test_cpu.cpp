// The CPU reference's passes on hand-made states: rest density, wall reflection, time step.
#include "fluid/cpu_backend.h"
#include "fluid/kernels.h"
#include "fluid/policy.h"
#include "test_util.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <cmath>
#include <tuple>

using namespace fluid;
using namespace fluid::test;

TEST_CASE("seeded liquid starts at rest density inside", "[cpu]") {
  for (double ratio : {1.5, 2.0, 3.0}) {
    Scene s = unit_box_scene();
    s.gravity = glm::dvec3(0.0);  // no weight: the plain lattice
    s.fluid.spacing = 0.02;
    s.fluid.smoothing_ratio = ratio;
    s.blocks = {{{0.3, 0.3, 0.3}, {0.7, 0.7, 0.7}}};
    validate_scene(s);
    const auto ps = seed_particles(s);
    const Plan plan = build_plan(s, static_cast<std::uint32_t>(ps.size()));
    CpuBackend cpu(plan);
    cpu.set_state(initial_state(ps));
    cpu.run_passes(0, plan.pass_index("density") + 1);
    const State st = cpu.get_state();
    std::size_t interior = 0;
    for (std::size_t i = 0; i < st.sorted.size(); ++i) {
      const glm::dvec3 x = st.sorted[i].position;
      const double inset = std::min({x.x - 0.3, x.y - 0.3, x.z - 0.3, 0.7 - x.x, 0.7 - x.y, 0.7 - x.z});
      if (inset < s.h()) continue;
      ++interior;
      REQUIRE(st.density[i] == Approx(s.fluid.rest_density).epsilon(1e-9));
    }
    CHECK(interior > 100);
  }
}

TEST_CASE("a seeded tank starts at rest density at its walls too", "[cpu][walls]") {
  // The boundary samples (boundary.h) continue the seeding lattice beyond the walls, so they
  // make up exactly what the walls take away: on a face, at an edge and at a corner, for either
  // density kernel (without gravity, so that the lattice is not compressed).
  for (const PressureForce force : {PressureForce::Conservative, PressureForce::Paper}) {
    DYNAMIC_SECTION(pressure_force_name(force)) {
      Scene s = unit_box_scene();
      s.gravity = glm::dvec3(0.0);
      s.fluid.pressure_force = force;
      s.fluid.spacing = 0.02;
      s.domain = {{0.0, 0.0, 0.0}, {0.2, 0.4, 0.2}};
      s.blocks = {{{0.0, 0.0, 0.0}, {0.2, 0.2, 0.2}}};
      validate_scene(s);
      const auto ps = seed_particles(s);
      const Plan plan = build_plan(s, static_cast<std::uint32_t>(ps.size()));
      CHECK(plan.boundary.terrain == 0);
      CHECK(plan.boundary.box == plan.boundary.positions.size());
      CpuBackend cpu(plan);
      cpu.set_state(initial_state(ps));
      cpu.run_passes(0, plan.pass_index("density") + 1);
      const State st = cpu.get_state();
      double worst = 0.0;
      std::size_t at_walls = 0;
      for (std::size_t i = 0; i < st.sorted.size(); ++i) {
        const glm::dvec3 x = st.sorted[i].position;
        if (x.y > 0.2 - s.h()) continue;  // the free surface has no wall to make up for it
        at_walls += std::min({x.x, x.y, x.z, 0.2 - x.x, 0.2 - x.z}) < s.h();
        worst = std::max(worst, std::abs(st.density[i] / s.fluid.rest_density - 1.0));
      }
      INFO("largest density error " << worst << " over " << at_walls << " particles within h of a wall");
      CHECK(at_walls > 300);
      CHECK(worst < 1e-9);
    }
  }
}

TEST_CASE("a seeded column starts settled: density rho_0 (1 + |g| d / k) at depth d", "[cpu][walls]") {
  Scene s = unit_box_scene();
  s.fluid.spacing = 0.02;
  s.domain = {{0.0, 0.0, 0.0}, {0.2, 0.7, 0.2}};
  s.blocks = {{{0.0, 0.0, 0.0}, {0.2, 0.6, 0.2}}};
  validate_scene(s);
  const auto ps = seed_particles(s);
  const Plan plan = build_plan(s, static_cast<std::uint32_t>(ps.size()));
  CpuBackend cpu(plan);
  cpu.set_state(initial_state(ps));
  cpu.run_passes(0, plan.pass_index("density") + 1);
  const State st = cpu.get_state();
  const double g = 9.81, k = s.fluid.stiffness;
  double worst = 0.0;
  for (std::size_t i = 0; i < st.sorted.size(); ++i) {
    const double y = st.sorted[i].position.y;
    if (y > 0.6 - 2.0 * s.h()) continue;  // the free surface's deficit
    const double d = 0.6 - y;             // depth below the block's top
    worst = std::max(worst, std::abs(st.density[i] / (s.fluid.rest_density * (1.0 + g * d / k)) - 1.0));
  }
  INFO("largest relative error " << worst);
  // Measured 0.26% (the lattice's compression is first order in |g| H / k = 0.6%); unsettled, 0.6%.
  CHECK(worst < 3e-3);
  // A soft block (|g| H / k = 5.9 at k = 1, beyond kMaxSeedCompression) starts on the plain
  // lattice: the first-order settling would have put its top layers below its bottom ones.
  s.fluid.stiffness = 1.0;
  const auto soft = seed_particles(s);
  REQUIRE(soft.size() == ps.size());
  for (const Particle& p : soft) {
    const glm::dvec3 cell = p.position / s.fluid.spacing - 0.5;
    CHECK(glm::length(cell - glm::round(cell)) < 1e-9);
  }
  // The bound: at k = 9.81 x 0.6 / 0.05 the block is settled, just softer and it is not.
  s.fluid.stiffness = 9.81 * 0.6 / kMaxSeedCompression * 1.001;
  CHECK(seed_particles(s)[ps.size() - 1].position.y < 0.59 - 1e-6);
  s.fluid.stiffness = 9.81 * 0.6 / kMaxSeedCompression * 0.999;
  CHECK(seed_particles(s)[ps.size() - 1].position.y == Approx(0.59).margin(1e-12));
}

namespace {

// One particle below the floor (y < 0) moving down and sideways, through the wall pass only.
Particle bounce(double c) {
  Scene s = unit_box_scene();
  s.collision_coefficient = c;
  const Plan plan = build_plan(s, 1);
  CpuBackend cpu(plan);
  State st = initial_state({{{0.5, -0.01, 0.5}, 0, {1.0, -2.0, 0.5}}});
  cpu.set_state(st);
  cpu.run_passes(plan.pass_index("wall_collision"), plan.pass_index("wall_collision") + 1);
  return cpu.get_state().particles[0];
}

}  // namespace

TEST_CASE("artificial viscosity pushes approaching particles apart and leaves receding ones alone",
          "[cpu][viscosity]") {
  // Two particles 0.02 m apart without gravity, walls or physical viscosity: too sparse for any
  // pressure (clamped at 0), so the forces pass gives Monaghan's term alone,
  // a_i = -m Pi_ij grad W, Pi_ij = -alpha c_s mu_ij / rho_ij, mu_ij = (h/2) v_ij . r / (r^2 + 0.01 (h/2)^2).
  const auto accel_of_left = [](double alpha, double approach) {
    Scene s = unit_box_scene();
    s.gravity = glm::dvec3(0.0);
    s.fluid.viscosity = 0.0;
    s.fluid.artificial_viscosity = alpha;
    s.boundary.particles = false;
    validate_scene(s);
    const std::vector<Particle> ps = {{{0.49, 0.5, 0.5}, 0, {approach, 0.0, 0.0}},
                                      {{0.51, 0.5, 0.5}, 1, {-approach, 0.0, 0.0}}};
    const Plan plan = build_plan(s, 2);
    CpuBackend cpu(plan);
    cpu.set_state(initial_state(ps));
    cpu.run_passes(0, plan.pass_index("forces") + 1);
    const State st = cpu.get_state();
    REQUIRE(st.pressure[0] == 0.0);
    REQUIRE(st.pressure[1] == 0.0);
    const std::size_t i = st.sorted[0].id == 0 ? 0 : 1, j = 1 - i;
    return std::make_tuple(st.accel[i], st.density[i], st.density[j], s);
  };
  const double alpha = 0.1, v = 0.5;
  const auto [a, rho_i, rho_j, s] = accel_of_left(alpha, v);
  const glm::dvec3 r(-0.02, 0.0, 0.0);  // x_i - x_j
  const double hs = 0.5 * s.h(), vr = glm::dot(glm::dvec3(2.0 * v, 0.0, 0.0), r);
  const double mu_ij = hs * vr / (glm::dot(r, r) + 0.01 * hs * hs);
  const double pi_ij = -alpha * std::sqrt(s.fluid.stiffness) * mu_ij / (0.5 * (rho_i + rho_j));
  const glm::dvec3 expect = -s.particle_mass() * pi_ij * kernels::pressure_grad(s.density_kernel(), r, s.h());
  CHECK(a.x < 0.0);  // away from the particle it approaches
  CHECK(a.x == Approx(expect.x).epsilon(1e-12));
  CHECK(std::abs(a.y) + std::abs(a.z) < 1e-12);
  CHECK(glm::length(std::get<0>(accel_of_left(alpha, -v))) == 0.0);  // receding: no term
  CHECK(glm::length(std::get<0>(accel_of_left(0.0, v))) == 0.0);     // alpha = 0: none
}

TEST_CASE("wall reflection follows the collision coefficient", "[cpu][collision]") {
  const Particle p1 = bounce(1.0), p2 = bounce(2.0);
  // c = 1: onto the wall, normal velocity zeroed, tangential velocity kept.
  CHECK(p1.position.y == 0.0);
  CHECK(p1.velocity.y == 0.0);
  CHECK(p1.velocity.x == 1.0);
  CHECK(p1.velocity.z == 0.5);
  // c = 2: mirrored position and normal velocity, speed kept.
  CHECK(p2.position.y == Approx(0.01));
  CHECK(p2.velocity.y == Approx(2.0));
  CHECK(glm::length(p2.velocity) == Approx(std::sqrt(1.0 + 4.0 + 0.25)));
  // In between, (c - 1) is the restitution of the normal velocity: the speed after the bounce
  // grows with c, i.e. the energy lost falls monotonically from c = 1 to none at c = 2.
  double last = glm::length(p1.velocity);
  for (double c : {1.25, 1.5, 1.75, 2.0}) {
    const double speed = glm::length(bounce(c).velocity);
    CHECK(speed > last);
    last = speed;
  }
}

TEST_CASE("adaptive time step takes the smallest bound", "[cpu][timestep]") {
  Scene s = unit_box_scene();
  s.time.dt.reset();
  s.time.cfl = 0.4;
  s.fluid.stiffness = 100.0;  // c_s = 10 m/s
  s.fluid.viscosity = 0.0;
  const Plan plan = build_plan(s, 1);
  CpuBackend cpu(plan);
  State st = initial_state({{{0.5, 0.5, 0.5}, 0, {0.0, 0.0, 0.0}}});
  const double h = s.h();
  const auto dt_for = [&](double vmax, double amax) {
    st.step = {vmax, amax, 0.0};
    cpu.set_state(st);
    cpu.run_passes(plan.pass_index("timestep"), plan.pass_index("timestep") + 1);
    return cpu.get_state().step.dt;
  };
  CHECK(dt_for(0.0, 0.0) == Approx(0.4 * h / 10.0));            // CFL with c_s alone
  CHECK(dt_for(10.0, 0.0) == Approx(0.4 * h / 20.0));           // CFL with |v|max
  CHECK(dt_for(0.0, 1e6) == Approx(0.4 * std::sqrt(h / 1e6)));  // force bound
  s.fluid.viscosity = 1e4;                                      // very viscous
  CpuBackend viscous(build_plan(s, 1));
  st.step = {0.0, 0.0, 0.0};
  viscous.set_state(st);
  viscous.run_passes(plan.pass_index("timestep"), plan.pass_index("timestep") + 1);
  CHECK(viscous.get_state().step.dt == Approx(kViscLambda * h * h * s.fluid.rest_density / 1e4));
}

TEST_CASE("emitting past the plan's capacity is an error, not an overflow", "[cpu][emitters]") {
  const Scene s = unit_box_scene();
  const auto ps = seed_particles(s);
  CpuBackend cpu(build_plan(s, static_cast<std::uint32_t>(ps.size()) + 2));
  cpu.set_state(initial_state(ps));
  CHECK(cpu.snapshot().particles.size() == ps.size());
  cpu.emit({{{0.5, 0.9, 0.5}, 1000, {0.0, -1.0, 0.0}}, {{0.52, 0.9, 0.5}, 1001, {0.0, -1.0, 0.0}}});
  CHECK(cpu.snapshot().particles.size() == ps.size() + 2);
  CHECK(cpu.snapshot().particles.back().id == 1001);
  REQUIRE_THROWS_AS(cpu.emit({{{0.5, 0.8, 0.5}, 1002, {0.0, 0.0, 0.0}}}), std::length_error);
  cpu.step();  // the emitted particles take part in the step
  CHECK(cpu.get_state().step.n_active == ps.size() + 2);
}

TEST_CASE("the plan gives every pass Direct3D 11 registers within feature level 11_0", "[plan]") {
  // A pass's UAVs are u0, u1, ... in binding order; what it reads is t<slot>; its sampler s0;
  // the parameters b0 (assign_registers, core/src/plan/plan.cpp). The D3D11 backend checks each
  // compiled shader against these.
  Scene scene = unit_box_scene();
  scene.blocks = {{{0.3, 0.3, 0.3}, {0.7, 0.7, 0.7}}};
  scene.terrain.shapes = {TerrainShape{}};  // a flat plane: the terrain passes and maps
  scene.terrain.shapes[0].height = 0.05;
  scene.terrain.source = TerrainSource::Shapes;
  scene.terrain.min = {scene.domain.min.x, scene.domain.min.z};
  scene.terrain.max = {scene.domain.max.x, scene.domain.max.z};
  scene.terrain.resolution = {8, 8};
  scene.output.surface = true;
  validate_scene(scene);
  const Plan plan = build_plan(scene, 64);
  REQUIRE(plan.pass_index("terrain_collision") > 0);
  std::vector<PassDesc> passes = plan.passes;
  passes.insert(passes.end(), plan.surface_passes.begin(), plan.surface_passes.end());
  passes.push_back(plan.surface_geometry);
  for (const PassDesc& pass : passes) {
    INFO(pass.name);
    std::uint32_t uavs = 0;
    for (const Binding& b : pass.bindings) {
      const bool sampler = plan.buffer(b.buffer).kind == ResourceKind::Sampler;
      if (b.access == Access::ReadWrite) CHECK(b.reg == uavs++);
      else if (b.access == Access::Uniform) CHECK(b.reg == 0u);
      else if (sampler) CHECK(b.reg == b.slot - FLUID_SAMPLER_SLOT_BASE);
      else CHECK(b.reg == b.slot);
    }
    CHECK(uavs <= kMaxUavRegisters);
  }
  CHECK(plan.passes[plan.pass_index("density")].bindings[4].reg == 0u);  // density: u0
  CHECK(plan.passes[plan.pass_index("density")].bindings[5].reg == 1u);  // pressure: u1

  // A pass that writes more buffers than 11_0 has UAV registers is refused, named.
  PassDesc wide = plan.passes[0];
  wide.name = "too_wide";
  wide.bindings.clear();
  for (std::uint32_t k = 0; k < 9; ++k) wide.bindings.push_back({k + 1, ResourceId::Density, Access::ReadWrite});
  CHECK_THROWS_WITH(assign_registers(wide, plan.buffers),
                    Catch::Contains("too_wide") && Catch::Contains("more than 8") && Catch::Contains("u0-u7"));
  PassDesc far = plan.passes[0];
  far.name = "far_read";
  far.bindings = {{200, ResourceId::Density, Access::Read}};
  CHECK_THROWS_WITH(assign_registers(far, plan.buffers), Catch::Contains("far_read") && Catch::Contains("t0-t127"));
  // A typed view (Buffer<T> / RWBuffer<T>) only of a typed buffer, in texels its elements hold:
  // density (4-byte elements) cannot be viewed as float4s, rank is no typed buffer.
  PassDesc view = plan.passes[0];
  view.name = "bad_view";
  view.bindings = {{1, ResourceId::Density, Access::Read, 0, TexelFormat::R32G32B32A32Float}};
  CHECK_THROWS_WITH(assign_registers(view, plan.buffers),
                    Catch::Contains("bad_view") && Catch::Contains("density") && Catch::Contains("R32G32B32A32_FLOAT"));
  view.bindings = {{1, ResourceId::Rank, Access::Read, 0, TexelFormat::R32Float}};
  CHECK_THROWS_WITH(assign_registers(view, plan.buffers), Catch::Contains("rank"));
  view.bindings = {{1, ResourceId::Sorted, Access::ReadWrite, 0, TexelFormat::R32Float}};
  CHECK_NOTHROW(assign_registers(view, plan.buffers));  // grid_order's view of the particles
}

TEST_CASE("the CPU reference has no geometry-shader route, and says so", "[cpu]") {
  // An optional capability of the Backend interface (the GPU backends' paper route).
  Scene scene = unit_box_scene();
  scene.blocks = {{{0.3, 0.3, 0.3}, {0.7, 0.7, 0.7}}};
  scene.output.surface = true;
  validate_scene(scene);
  CpuBackend cpu(build_plan(scene, static_cast<std::uint32_t>(seed_particles(scene).size())));
  const Backend& b = cpu;
  CHECK_FALSE(b.has_geometry_shader_route());
  CHECK_THROWS_WITH(cpu.surface_geometry_shader(),
                    Catch::Contains("'cpu'") && Catch::Contains("geometry-shader route"));
}

TEST_CASE("the CPU reference keeps nothing on a device: no device buffers, no raw reads, and says so", "[cpu]") {
  // The other optional capabilities of the Backend interface (the GPU backends' buffers).
  Scene scene = unit_box_scene();
  scene.blocks = {{{0.3, 0.3, 0.3}, {0.7, 0.7, 0.7}}};
  validate_scene(scene);
  CpuBackend cpu(build_plan(scene, static_cast<std::uint32_t>(seed_particles(scene).size())));
  Backend& b = cpu;
  CHECK_FALSE(b.has_device_buffers());
  CHECK_FALSE(b.has_raw_buffers());
  CHECK_THROWS_WITH(b.surface_on_device(), Catch::Contains("'cpu'") && Catch::Contains("surface"));
  CHECK_THROWS_WITH(b.particles_on_device(), Catch::Contains("'cpu'") && Catch::Contains("particles"));
  CHECK_THROWS_WITH(b.read_buffer(ResourceId::Particles), Catch::Contains("'cpu'") && Catch::Contains("read"));
}
