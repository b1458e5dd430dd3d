// pass_check.h - one pass of the step on a GPU backend against the CPU reference (or another
// backend) from the same state, with the tolerances derived in test_vulkan.cpp; shared by the
// Vulkan, HLSL and Direct3D 11 tests.
#pragma once

#include "fluid/collision.h"
#include "fluid/compare.h"
#include "fluid/policy.h"
#include "fluid/terrain.h"
#include "test_util.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace fluid::test {

// ---- scenes -------------------------------------------------------------------------------------

// A 0.6 x 0.6 x 0.3 m box over rough ground (a plane at 0.1 m with 5 cm of noise at a 3 cm
// wavelength), a block of 1600 particles thrown down onto it; fixed dt.
inline Scene rough_ground_scene() {
  Scene s;
  s.name = "rough_ground";
  s.domain = {{0.0, 0.0, 0.0}, {0.6, 0.6, 0.3}};
  s.fluid.spacing = 0.02;
  s.fluid.viscosity = 0.2;
  s.blocks = {{{0.1, 0.22, 0.05}, {0.5, 0.38, 0.25}}};
  s.time.dt = 2.5e-4;
  s.terrain.source = TerrainSource::Shapes;
  s.terrain.min = {0.0, 0.0};
  s.terrain.max = {0.6, 0.3};
  s.terrain.resolution = {120, 60};
  TerrainShape plane;
  plane.type = ShapeType::Plane;
  plane.height = 0.1;
  TerrainShape noise;
  noise.type = ShapeType::Noise;
  noise.wavelength = 0.03;
  noise.amplitude = 0.05;
  noise.seed = 5;
  s.terrain.shapes = {plane, noise};
  validate_scene(s);
  return s;
}

// ---- every pass once ----------------------------------------------------------------------------

// Particles more than float rounding of a height (1e-6 m) under the map.
inline std::uint64_t below_terrain(const HeightField& f, const std::vector<Particle>& ps) {
  std::uint64_t n = 0;
  for (const auto& p : ps) n += !f.empty() && terrain_clearance(f, p.position) < -1e-6;
  return n;
}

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
// The terrain collision's are test_collision.cpp's.
inline const std::map<std::string, double> kTolerance = {
    {"sorted.position", 1e-7},
    {"sorted.velocity", 1e-7},
    {"particles.position", 1e-6},
    {"particles.velocity", 1e-6},
    {"accel", 1e-4},
    {"particle_normal", 1e-5},
    {"step.max_speed", 1e-6},
    {"step.max_accel", 1e-4},
    {"step.dt", 1e-5},
    // DFSPH (dfsph_*.hlsl): sums like the forces' (the factor's of squares, so closer), the
    // solves' sources and residuals of sums of differences that partly cancel.
    {"dfsph_factor", 1e-5},
    {"dfsph_source", 1e-4},
    {"dfsph_kappa", 1e-4},
    {"dfsph_accel", 1e-4},
    {"dfsph_velocity", 1e-6},
    {"dfsph_boundary_grad", 1e-5},
    {"dfsph_warm", 1e-4},
    {"dfsph_partials", 1e-4},
    {"solve.error", 1e-4},
    {"step.error_divergence", 1e-4},
    {"step.error_density", 1e-4},
    {"dfsph_boundary_kappa", 1e-4},
};

struct Figure {
  std::string pass, field, against;
  double max_abs, scale, relative;
  std::size_t mismatches;
};

// A block of liquid thrown at rough ground (rough_ground_scene) with the given pressure force,
// 240 CPU steps on (0.06 s: it has hit the ground and is splashing on it): the state every
// pass of a GPU backend is checked from over a terrain. Its plan has the terrain variants.
struct TerrainSplash {
  Scene scene;
  Plan plan;
  State state;
};
inline TerrainSplash rough_ground_splash(PressureForce force) {
  TerrainSplash t;
  t.scene = rough_ground_scene();
  t.scene.fluid.pressure_force = force;
  auto ps = seed_particles(t.scene);
  for (auto& p : ps) p.velocity = {0.0, -1.5, 0.0};
  t.plan = build_plan(t.scene, static_cast<std::uint32_t>(ps.size()));
  REQUIRE(t.plan.pass_index("terrain_collision") == t.plan.passes.size() - 1);
  REQUIRE(t.plan.boundary.terrain > 0);  // the ground's boundary samples
  CpuBackend cpu(t.plan);
  cpu.set_state(initial_state(ps));
  for (int i = 0; i < 240; ++i) cpu.step();
  t.state = cpu.get_state();
  return t;
}

// The figures as a Markdown table, shown with `-s` (a passing assertion's message).
inline void report_figures(const std::string& title, const std::vector<Figure>& figures) {
  std::ostringstream s;
  s << title << "\n| pass | field | against | max abs diff | scale | relative | mismatches |\n";
  for (const Figure& f : figures) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "| %s | %s | %s | %.3g | %.4g | %.2g | %zu |\n", f.pass.c_str(), f.field.c_str(),
                  f.against.c_str(), f.max_abs, f.scale, f.relative, f.mismatches);
    s << buf;
  }
  SUCCEED(s.str());
}

// Checks `got` (a GPU backend's state after `pass`) against `ref` (the CPU's, or another
// backend's), both run from `input`, with the tolerances above; records the differences in
// `figures` when given, labelled `against`.
inline void check_pass(const Scene& scene, const Plan& plan, const PassDesc& pass, const State& input, const State& ref,
                       State got, const std::string& against = "cpu", std::vector<Figure>* figures = nullptr) {
  INFO("against " << against << ", pass " << pass.name);
  if (pass.shader == ShaderId::WallCollision) {
    // A particle within float rounding (1e-6 m) of a wall may be reflected on one and not the other.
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
    CHECK(ambiguous <= ref.particles.size() / 10);
  }
  if (pass.shader == ShaderId::GridCount) {
    // A particle within float rounding (1e-6 m) of a cell face may be binned into the neighbour.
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
    if (moved > 0) got.cell_of = ref.cell_of, got.cell_count = ref.cell_count, got.rank = ref.rank;
  }
  if (pass.shader == ShaderId::DfsphDensityInit || pass.shader == ShaderId::DfsphFactor) {
    // The warm start is a branch on the source (rho* > rho_0, a compression > 0): a particle
    // within float rounding (1e-5) of it may start warm on one backend and cold on the other.
    const bool density = pass.shader == ShaderId::DfsphDensityInit;
    std::size_t flipped = 0;
    for (std::size_t i = 0; i < ref.dfsph_kappa.size() && i < ref.step.n_active; ++i) {
      if ((ref.dfsph_kappa[i] == 0.0) == (got.dfsph_kappa[i] == 0.0)) continue;
      // (the density solve's branch is on rho_i / rho_0 + dt D_i + dt^2 a_i . G_i: dfsph_density_init.hlsl)
      const double dt = ref.step.dt;
      const double s = density
                           ? ref.dfsph_source[i] + dt * dt * glm::dot(ref.accel[i], ref.dfsph_boundary_grad[i]) - 1.0
                           : ref.dfsph_source[i];
      INFO("particle " << i << " starts warm on one backend only, its source " << s << " from the threshold");
      CHECK(std::abs(s) <= 1e-5);
      got.dfsph_kappa[i] = ref.dfsph_kappa[i];
      ++flipped;
    }
    CHECK(flipped <= ref.step.n_active / 100 + 1);
  }
  double terrain_tol_x = 0.0, terrain_tol_v = 0.0;
  if (pass.shader == ShaderId::TerrainCollision) {
    // Positions within 1e-5 m, velocities within 1e-4 of the largest speed, except particles
    // whose search took the other branch at a sample within rounding of the surface (<= 1%).
    double vmax = 0.0;
    for (const auto& p : ref.particles) vmax = std::max(vmax, glm::length(p.velocity));
    terrain_tol_x = 1e-5, terrain_tol_v = 1e-4 * vmax;
    std::size_t far = 0, collided = 0;
    for (std::size_t i = 0; i < ref.particles.size(); ++i) {
      collided += ref.particles[i].position != input.particles[i].position;
      if (glm::length(ref.particles[i].position - got.particles[i].position) <= terrain_tol_x &&
          glm::length(ref.particles[i].velocity - got.particles[i].velocity) <= terrain_tol_v)
        continue;
      got.particles[i] = ref.particles[i];
      ++far;
    }
    INFO(collided << " particles collided; " << far << " differ beyond the tolerance");
    // The ground's boundary samples hold the splash above the map: here none may collide (the
    // collision pass's agreement on particles that do is test_collision.cpp's, on a state where
    // the collision corrects hundreds).
    CHECK(far <= ref.particles.size() / 100);
    CHECK(below_terrain(plan.terrain, got.particles) == 0);
  }
  for (const FieldDiff& d : diff_pass_outputs(pass, ref, got)) {
    INFO("field " << d.field << ": max |diff| " << d.max_abs << ", scale " << d.scale << ", mismatches " << d.mismatches
                  << " of " << d.count);
    if (figures) figures->push_back({pass.name, d.field, against, d.max_abs, d.scale, d.relative(), d.mismatches});
    CHECK(d.mismatches == 0);
    if (d.field == "density") {
      CHECK(d.max_abs <= 1e-5 * scene.fluid.rest_density);
    } else if (d.field == "pressure" || d.field == "boundary_pressure") {
      CHECK(d.max_abs <= 1e-5 * scene.fluid.stiffness * scene.fluid.rest_density);
      if (figures) figures->back().relative = d.max_abs / (scene.fluid.stiffness * scene.fluid.rest_density);
    } else if (pass.shader == ShaderId::TerrainCollision && d.field == "particles.position") {
      CHECK(d.max_abs <= terrain_tol_x);
    } else if (pass.shader == ShaderId::TerrainCollision && d.field == "particles.velocity") {
      CHECK(d.max_abs <= terrain_tol_v);
    } else if (auto t = kTolerance.find(d.field); t != kTolerance.end()) {
      CHECK(d.max_abs <= t->second * d.scale);
    } else {
      CHECK(d.max_abs == 0.0);
    }
  }
}

// What the whole-run comparisons hold two backends' particles against each other by.
struct ParticleSummary {
  double kinetic = 0.0;
  glm::dvec3 com{0.0}, lo{1e30}, hi{-1e30};
};

inline ParticleSummary summarise_particles(const std::vector<Particle>& ps, double mass) {
  ParticleSummary s;
  for (const auto& p : ps) {
    s.kinetic += 0.5 * mass * glm::dot(p.velocity, p.velocity);
    s.com += p.position / static_cast<double>(ps.size());
    s.lo = glm::min(s.lo, p.position);
    s.hi = glm::max(s.hi, p.position);
  }
  return s;
}

// ---- the terrain's textures, on tiny maps -----------------------------------------------------

// 1 x 1, a row, a column, 2 x 2 and non-square maps: the gather's corner, its component order,
// and clamp-to-edge along an axis of one texel.
inline std::vector<glm::uvec2> tiny_map_sizes() { return {{1, 1}, {1, 5}, {6, 1}, {2, 2}, {3, 7}, {8, 3}}; }

// A map of nx x nz texels over [0.1, 0.5] x [0.05, 0.25] (inside rough_ground_scene's 0.6 x 0.3 m
// box, so that points between the map and the walls are outside it), random heights in
// [0.1, 0.3] m and random upward unit normals, so that any texel or gather-component mix-up shows.
inline HeightField tiny_map(glm::uvec2 size, std::uint32_t seed) {
  HeightField f;
  f.min = {0.1, 0.05};
  f.max = {0.5, 0.25};
  f.nx = size.x, f.nz = size.y;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> height(0.1, 0.3), tilt(-0.6, 0.6);
  for (std::uint32_t i = 0; i < f.nx * f.nz; ++i) {
    f.height.push_back(static_cast<float>(height(rng)));
    f.normal.push_back(glm::vec3(glm::normalize(glm::dvec3(tilt(rng), 1.0, tilt(rng)))));
  }
  return f;
}

// Where the lookups are exercised: every texel centre, every midpoint between neighbouring
// centres, the map's corners and edges, points between the map and the walls (outside it:
// clamped to its border texels) and random points over the whole box.
inline std::vector<glm::dvec2> map_sample_points(const HeightField& f) {
  std::vector<glm::dvec2> out;
  const glm::dvec2 t = f.texel();
  for (std::uint32_t k = 0; k < f.nz; ++k)
    for (std::uint32_t i = 0; i < f.nx; ++i) {
      const glm::dvec2 c = f.min + t * (glm::dvec2(i, k) + 0.5);
      out.push_back(c);
      if (i + 1 < f.nx) out.push_back(c + glm::dvec2(0.5 * t.x, 0.0));
      if (k + 1 < f.nz) out.push_back(c + glm::dvec2(0.0, 0.5 * t.y));
      if (i + 1 < f.nx && k + 1 < f.nz) out.push_back(c + 0.5 * t);
    }
  for (double x : {f.min.x, 0.5 * (f.min.x + f.max.x), f.max.x})
    for (double z : {f.min.y, 0.5 * (f.min.y + f.max.y), f.max.y}) out.push_back({x, z});
  for (double x : {0.02, 0.3, 0.58})
    for (double z : {0.01, 0.15, 0.29}) out.push_back({x, z});  // outside the map, or across it
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(0.0, 0.6), uz(0.0, 0.3);
  for (int n = 0; n < 64; ++n) out.push_back({ux(rng), uz(rng)});
  return out;
}

// terrain_collision over a tiny map on the CPU: particles at the floor (below the map from the
// start: A = B) at the sample points, which the pass puts at the height there + terrain_eps,
// reflecting v = (0, -1, 0) off the normal there.
struct TinyMapRun {
  HeightField map;
  Plan plan;
  std::size_t pass = 0;
  State input, ref;
};

inline TinyMapRun tiny_map_run(glm::uvec2 size) {
  TinyMapRun run;
  run.map = tiny_map(size, 100 * size.x + size.y);
  std::vector<Particle> ps;
  for (const glm::dvec2& p : map_sample_points(run.map))
    ps.push_back({{p.x, 0.0, p.y}, static_cast<std::uint32_t>(ps.size()), {0.0, -1.0, 0.0}});
  Scene scene = rough_ground_scene();
  scene.blocks = {{{0.1, 0.32, 0.05}, {0.5, 0.4, 0.25}}};  // above the tiny map's heights (0.1 to 0.3 m)
  run.plan = build_plan(scene, static_cast<std::uint32_t>(ps.size()), run.map);
  REQUIRE(run.plan.terrain.nx == size.x);
  run.input = initial_state(ps);
  run.input.sorted = ps;
  run.pass = run.plan.pass_index("terrain_collision");
  CpuBackend cpu(run.plan);
  cpu.set_state(run.input);
  cpu.run_passes(run.pass, run.pass + 1);
  run.ref = cpu.get_state();
  // The CPU's result is the reference's lookups themselves.
  const double eps = run.plan.params.terrain_eps, c = run.plan.scene.collision_coefficient;
  for (const Particle& p : run.ref.particles) {
    const glm::dvec3 x = p.position, n = sample_normal(run.map, x.x, x.z);
    REQUIRE(x.y == Approx(sample_height(run.map, x.x, x.z) + eps).margin(1e-12));
    REQUIRE(glm::length(p.velocity - (glm::dvec3(0.0, -1.0, 0.0) + c * n.y * n)) < 1e-12);
  }
  return run;
}

// A GPU backend on a TinyMapRun: its textures read back as uploaded (texel (i, k) = [i + nx k]),
// and its terrain_collision within float rounding of the CPU's (heights of 0.1 to 0.3 m: 3e-8 m
// an ulp; the bilinear blend in float is within a few ulps of the double one, the normals
// likewise).
template <class Gpu>
void check_tiny_map(Gpu& gpu, const TinyMapRun& run) {
  std::vector<float> heights(run.map.height.size());
  std::vector<gpu::float4> normals(run.map.normal.size());
  const auto hb = gpu.read_buffer(ResourceId::Heights), nb = gpu.read_buffer(ResourceId::Normals);
  REQUIRE(hb.size() == heights.size() * sizeof(float));
  REQUIRE(nb.size() == normals.size() * sizeof(gpu::float4));
  std::memcpy(heights.data(), hb.data(), hb.size());
  std::memcpy(normals.data(), nb.data(), nb.size());
  CHECK(heights == run.map.height);
  for (std::size_t t = 0; t < normals.size(); ++t)
    CHECK(glm::vec3(normals[t].x, normals[t].y, normals[t].z) == run.map.normal[t]);
  gpu.set_state(run.input);
  gpu.run_passes(run.pass, run.pass + 1);
  const State got = gpu.get_state();
  double dx = 0.0, dv = 0.0;
  for (std::size_t i = 0; i < run.ref.particles.size(); ++i) {
    dx = std::max(dx, glm::length(got.particles[i].position - run.ref.particles[i].position));
    dv = std::max(dv, glm::length(got.particles[i].velocity - run.ref.particles[i].velocity));
  }
  INFO("max |position - cpu| " << dx << " m, max |velocity - cpu| " << dv << " m/s over " << run.ref.particles.size()
                               << " points");
  CHECK(dx <= 2e-7);
  CHECK(dv <= 1e-6);
}

}  // namespace fluid::test
