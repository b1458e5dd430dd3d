// policy.h - the method's numbers that are choices, apart from the pass schema of plan.h.
//
// What a scene's liquid starts as and what a sane run of it keeps to: the particles seeded on
// the lattice (and, defined in policy.cpp, Scene::particle_mass and particle_volume, the
// lattice sums they come from), the adaptive step's constants and its bound at t = 0, the
// speeds and densities past which a run has blown up, the collision search's lengths in texels
// of the height map, and the physics of the uniform block a backend uploads. plan.cpp builds
// the pass list from these; the CPU reference, the runner and the tests read them directly.
#pragma once

#include "fluid/interop.h"
#include "fluid/scene.h"
#include "fluid/state.h"
#include "fluid/terrain.h"

#include <vector>

namespace fluid {

// Constants of the adaptive time step (docs/method.md §1), documented in the README:
//   dt = min(cfl h / (c_s + |v|max), cfl sqrt(h / |a|max), kViscLambda h^2 rho_0 / mu, kDtMax)
// The viscous bound: explicit viscosity, eq. (14), damps the mode v_j = -v_i at the rate
// 2 mu / rho sum_j (m / rho) lap W_visc = 27.2 mu / (rho h^2) on the seeding lattice (h = 2
// spacings), so a step of 2 / rate = 0.0736 h^2 rho / mu or longer makes it grow. 0.05 keeps a
// third of margin for compressed liquid (more neighbours). tests/vulkan/test_extremes.cpp holds a block at
// mu = 1e3 at rest on this bound (at 0.125 it blew up within 50 steps).
inline constexpr double kViscLambda = 0.05;
inline constexpr double kDtMax = 5e-3;  // s, upper bound on any adaptive step

// Fastest speed a sane run of the scene can reach: 10 x (sqrt(2 |g| L) + the fastest emitter)
// + c_s / 2, with L the domain's diagonal (free fall across the whole box) and c_s = sqrt(k) the
// speed of sound. The liquid's speeds come from falling and pouring; a weakly compressible liquid
// whose pressure drives particles to Mach 0.5 (a density error of the order of 25%) has left the
// model. A run whose particles exceed it has blown up. (A limit of 10 (c_s + sqrt(2 |g| L)) would
// let 1,730 m/s through at k = 1e7.)
double speed_limit(const Scene& scene);

// The adaptive step's bound at t = 0 (liquid at rest, |v| = 0, |a| = |g|). WCSPH: the smallest
// of the CFL bound cfl h / c_s, the viscous bound kViscLambda h^2 rho_0 / mu (infinite for mu = 0)
// and kDtMax; its force bound needs the accelerations and is left out. DFSPH (whose CFL bound is
// on |v| alone, infinite at rest): the force bound sqrt(eta l / |g|) (eta = fluid.density_error,
// l the spacing; method.md, "DFSPH"), the viscous bound, tension_dt_bound where gamma > 0, and
// kDtMax. A fixed time.dt above it is likely to blow up (fluidsim warns); `fluidsim stability`
// and `fluidsim accuracy` run multiples of it.
struct DtBound {
  double cfl = 0.0, force = 0.0, viscous = 0.0, tension = 0.0, max = kDtMax;  // s; infinite where absent
  double dt() const;
  // "CFL (cfl h / c_s)", "force (sqrt(eta l / |g|))", "viscous (...)", "tension (...)" or "kDtMax": the smallest
  const char* term() const;
};
DtBound dt_bounds(const Scene& scene);
// Backend::set_dt_cap's check: std::invalid_argument unless 0 < seconds <= kDtMax.
void check_dt_cap(double seconds);
double dt_bound(const Scene& scene);  // dt_bounds(scene).dt()

// Densities a sane run keeps: rho / rho_0 in [kMinDensityRatio x the density of a particle
// alone (m W_poly6(0) / rho_0), kMaxDensityRatio] (the runner's blow-up check). No density can be
// below a particle's own share, so the lower end catches broken densities; the upper end catches
// a collapsed liquid (particles clumped at 0.58 of their spacing; 64 coincident particles: 12).
// Not 2: a 30 m/s drop onto spikes at k = 1000 (Mach 0.95) peaks at 3.35 rho_0 on impact and is
// otherwise sane (no penetration, speeds far below the limit; test_collision.cpp).
inline constexpr double kMaxDensityRatio = 5.0;
inline constexpr double kMinDensityRatio = 0.5;
double min_density_ratio(const Scene& scene);  // kMinDensityRatio m W_poly6(0) / rho_0

// Particles on the lattice of each block, ids in order, each block settled under gravity (its
// layers closer by the hydrostatic compression of eq. 12, policy.cpp) when its largest
// compression |g| H / k is at most kMaxSeedCompression; a softer block, or any with the DFSPH
// solver (incompressible), starts on the plain lattice.
inline constexpr double kMaxSeedCompression = 0.05;
std::vector<Particle> seed_particles(const Scene& scene);

// The collision search's constants, tied to the height map's texel (docs/method.md §2): samples of
// the linear search at most half a texel apart horizontally (a bilinear map cannot turn twice
// within a texel), bisection down to a thousandth of a texel, corrected particles put a
// ten-thousandth of a texel (plus float rounding of the height) above the surface.
inline constexpr double kTerrainStepTexels = 0.5;
inline constexpr double kTerrainToleranceTexels = 1e-3;
inline constexpr double kTerrainEpsTexels = 1e-4;

// DFSPH with surface tension gamma > 0: the step's bound cfl sqrt(l / a_gamma), l the particle
// spacing and a_gamma = gamma m 32 / (pi h^3) the cohesion's acceleration scale (policy.cpp);
// 0 otherwise (no bound). WCSPH's force bound on |a|max holds its surface tension.
double tension_dt_bound(const Scene& scene);

// The uniform block's physics for a scene: the method's flags (adaptive step, clamped pressure,
// the boundary samples, the pressure force), the kernels' scaled constants, mass, stiffness,
// viscosity, the boundary's friction, and the step's bounds. The layout (domain, grid,
// counts) is build_plan's.
void set_physics_params(gpu::SimParams& p, const Scene& scene);
// With a terrain (a non-empty map): FLUID_FLAG_TERRAIN, the map's box, texel and size, and the
// collision search's step, tolerance and lift in metres for that texel.
void set_terrain_params(gpu::SimParams& p, const HeightField& t);

}  // namespace fluid
