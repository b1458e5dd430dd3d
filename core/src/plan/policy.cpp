// policy.cpp - the method's choices of numbers (policy.h): the lattice sums behind the particle
// mass and volume, seeding, the step's bounds, the blow-up limits, and the
// physics of the uniform block.
#include "fluid/policy.h"

#include "fluid/kernels.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace fluid {

kernels::DensityKernel Scene::density_kernel() const {
  return fluid.pressure_force == PressureForce::Paper ? kernels::DensityKernel::Poly6 : kernels::DensityKernel::Cubic;
}

namespace {

// The sum of the kernel over the seeding lattice around a particle.
double lattice_sum(const Scene& scene, kernels::DensityKernel kernel) {
  const double s = scene.fluid.spacing, h = scene.h();
  const int n = static_cast<int>(std::ceil(h / s));
  double sum = 0.0;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) sum += kernels::density_kernel(kernel, s * s * (i * i + j * j + k * k), h);
  return sum;
}

}  // namespace

double Scene::particle_mass() const { return fluid.rest_density / lattice_sum(*this, density_kernel()); }

double Scene::particle_volume() const { return 1.0 / lattice_sum(*this, kernels::DensityKernel::Poly6); }

double speed_limit(const Scene& scene) {
  const double diagonal = glm::length(scene.domain.max - scene.domain.min);
  double emitted = 0.0;
  for (const Emitter& e : scene.emitters) emitted = std::max(emitted, e.speed);
  return 10.0 * (std::sqrt(2.0 * glm::length(scene.gravity) * diagonal) + emitted) +
         0.5 * std::sqrt(scene.fluid.stiffness);
}

double DtBound::dt() const { return std::min({cfl, force, viscous, tension, max}); }

const char* DtBound::term() const {
  const double d = dt();
  if (cfl == d) return "CFL (cfl h / c_s)";
  if (force == d) return "force (sqrt(eta l / |g|))";
  if (viscous == d) return "viscous (kViscLambda h^2 rho_0 / mu)";
  if (tension == d) return "tension (cfl sqrt(l / a_gamma))";
  return "kDtMax";
}

DtBound dt_bounds(const Scene& scene) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  const double h = scene.h();
  DtBound b;
  b.cfl = b.force = b.tension = inf;
  if (scene.fluid.solver == Solver::Dfsph) {
    const double g = glm::length(scene.gravity);
    if (g > 0.0) b.force = std::sqrt(scene.fluid.density_error * scene.fluid.spacing / g);
    const double tension = tension_dt_bound(scene);
    if (tension > 0.0) b.tension = tension;
  } else {
    b.cfl = scene.time.cfl * h / std::sqrt(scene.fluid.stiffness);
  }
  const double mu = std::max(scene.fluid.viscosity, scene.boundary.viscosity);  // the liquid's, the boundary's
  b.viscous = mu > 0.0 ? kViscLambda * h * h * scene.fluid.rest_density / mu : inf;
  b.max = kDtMax;
  return b;
}

double dt_bound(const Scene& scene) { return dt_bounds(scene).dt(); }

double min_density_ratio(const Scene& scene) {
  return kMinDensityRatio * scene.particle_mass() * kernels::density_kernel(scene.density_kernel(), 0.0, scene.h()) /
         scene.fluid.rest_density;
}

std::vector<Particle> seed_particles(const Scene& scene) {
  std::vector<Particle> out;
  const double s = scene.fluid.spacing;
  for (const Box& b : scene.blocks) {
    // Lattice points at min + s (i + 1/2) that lie inside the block.
    const glm::dvec3 extent = b.max - b.min;
    const auto n = [&](int a) { return static_cast<std::uint32_t>(std::floor(extent[a] / s + 1e-9)); };
    const std::uint32_t nx = n(0), ny = n(1), nz = n(2);
    // The block's lowest and highest corner along -g, and its height between them.
    const double g = glm::length(scene.gravity);
    const glm::dvec3 up = g > 0.0 ? -scene.gravity / g : glm::dvec3(0.0, 1.0, 0.0);
    double z_lo = INFINITY, z_hi = -INFINITY;
    glm::dvec3 bottom = b.min;
    for (int c = 0; c < 8; ++c) {
      const glm::dvec3 corner((c & 1) ? b.max.x : b.min.x, (c & 2) ? b.max.y : b.min.y, (c & 4) ? b.max.z : b.min.z);
      const double z = glm::dot(corner, up);
      if (z < z_lo) z_lo = z, bottom = corner;
      z_hi = std::max(z_hi, z);
    }
    const double height = z_hi - z_lo;
    // The settling below is first order in |g| H / k; beyond kMaxSeedCompression it is not the
    // column's equilibrium (at |g| H / k >= 1 it would even reverse the layers), so a block that
    // soft starts on the plain lattice and falls into its compression.
    // (A DFSPH liquid is incompressible: its rest state is the plain lattice.)
    const bool settle =
        scene.fluid.solver == Solver::Wcsph && g > 0.0 && g * height / scene.fluid.stiffness <= kMaxSeedCompression;
    for (std::uint32_t k = 0; k < nz; ++k)
      for (std::uint32_t j = 0; j < ny; ++j)
        for (std::uint32_t i = 0; i < nx; ++i) {
          Particle p;
          p.position = b.min + s * (glm::dvec3(i, j, k) + 0.5);
          // Settled under gravity: a layer at height z above the block's bottom (along -g) holds
          // the weight of the liquid above it, p = rho_0 |g| (H - z), which eq. (12) balances at
          // rho = rho_0 (1 + |g| (H - z) / k); the layers' spacing shrinks by that factor, so
          // z' = z - (|g| / k) (H z - z^2 / 2) to first order in |g| H / k (0.6% for a 0.6 m
          // column at k = 1000). A liquid seeded on the plain lattice starts without pressure and
          // falls into it: the column then rings at its acoustic mode for seconds.
          if (settle) {
            const double z = glm::dot(p.position - bottom, up);
            p.position -= (g / scene.fluid.stiffness) * (height * z - 0.5 * z * z) * up;
          }
          p.id = static_cast<std::uint32_t>(out.size());
          out.push_back(p);
        }
  }
  return out;
}

void set_physics_params(gpu::SimParams& p, const Scene& scene) {
  const double h = scene.h();
  const double pi = std::numbers::pi;
  p.flags = (scene.time.dt ? 0u : FLUID_FLAG_ADAPTIVE_DT) |
            (scene.fluid.clamp_negative_pressure ? FLUID_FLAG_CLAMP_PRESSURE : 0u) |
            (scene.boundary.particles ? FLUID_FLAG_BOUNDARY : 0u) |
            (scene.fluid.pressure_force == PressureForce::Paper ? FLUID_FLAG_PAPER_PRESSURE : 0u) |
            (scene.fluid.solver == Solver::Dfsph ? FLUID_FLAG_DFSPH : 0u);
  p.h = static_cast<float>(h);
  p.h2 = static_cast<float>(h * h);
  p.mass = static_cast<float>(scene.particle_mass());
  p.rest_density = static_cast<float>(scene.fluid.rest_density);
  p.stiffness = static_cast<float>(scene.fluid.stiffness);
  p.viscosity = static_cast<float>(scene.fluid.viscosity);
  p.collision_c = static_cast<float>(scene.collision_coefficient);
  p.cfl = static_cast<float>(scene.time.cfl);
  p.poly6_scaled = static_cast<float>(315.0 / (64.0 * pi * h * h * h));
  p.spiky_scaled = static_cast<float>(45.0 / (pi * std::pow(h, 4)));
  p.visc_scaled = static_cast<float>(45.0 / (pi * std::pow(h, 5)));
  p.cubic_scaled = static_cast<float>(kernels::cubic_coef(h));
  p.cubic_grad_scaled = static_cast<float>(kernels::cubic_coef(h) / h);
  p.boundary_viscosity = static_cast<float>(scene.boundary.viscosity);
  p.artificial_viscosity = static_cast<float>(scene.fluid.artificial_viscosity);
  p.tension = {static_cast<float>(scene.fluid.surface_tension), static_cast<float>(scene.boundary.adhesion),
               static_cast<float>(32.0 / (pi * h * h * h)), static_cast<float>(0.007 / (h * h * h))};
  p.inv_h = static_cast<float>(1.0 / h);
  p.sound_speed = static_cast<float>(std::sqrt(scene.fluid.stiffness));
  p.dt_fixed = static_cast<float>(scene.time.dt.value_or(0.0));
  p.dt_max = static_cast<float>(kDtMax);
  p.visc_lambda = static_cast<float>(kViscLambda);
  p.density_error = static_cast<float>(scene.fluid.density_error);
  p.xsph = scene.fluid.solver == Solver::Dfsph ? static_cast<float>(scene.fluid.xsph) : 0.0f;
  p.divergence_error = static_cast<float>(scene.fluid.divergence_error);
  p.min_iterations = scene.fluid.min_iterations;
  p.max_iterations = scene.fluid.max_iterations;
  p.volume = static_cast<float>(scene.particle_mass() / scene.fluid.rest_density);
  p.spacing = static_cast<float>(scene.fluid.spacing);
  p.dt_tension = static_cast<float>(tension_dt_bound(scene));
}

double tension_dt_bound(const Scene& scene) {
  const double gamma = scene.fluid.surface_tension;
  if (scene.fluid.solver != Solver::Dfsph || !(gamma > 0.0)) return 0.0;
  const double h = scene.h();
  // The cohesion's acceleration scale gamma m 32 / (pi h^3) (Akinci et al. 2013's C at its
  // peak, per unit mass, times 64: the sum over a particle's neighbours), and the force bound's
  // form on the particle diameter: dt <= cfl sqrt(l / a).
  const double a = gamma * scene.particle_mass() * 32.0 / (std::numbers::pi * h * h * h);
  return scene.time.cfl * std::sqrt(scene.fluid.spacing / a);
}

void set_terrain_params(gpu::SimParams& p, const HeightField& t) {
  if (t.empty()) return;
  p.flags |= FLUID_FLAG_TERRAIN;
  const glm::dvec2 texel = t.texel();
  const double tau = std::min(texel.x, texel.y);
  double top = 0.0, slope = 0.0;
  for (float hgt : t.height) top = std::max(top, std::abs(static_cast<double>(hgt)));
  for (std::uint32_t k = 0; k < t.nz; ++k)
    for (std::uint32_t i = 0; i < t.nx; ++i) {
      const double hgt = t.height[i + t.nx * k];
      if (i + 1 < t.nx) slope = std::max(slope, std::abs(t.height[i + 1 + t.nx * k] - hgt) / texel.x);
      if (k + 1 < t.nz) slope = std::max(slope, std::abs(t.height[i + t.nx * (k + 1)] - hgt) / texel.y);
    }
  const double reach = std::max({std::abs(t.min.x), std::abs(t.min.y), std::abs(t.max.x), std::abs(t.max.y)});
  p.terrain_box = {static_cast<float>(t.min.x), static_cast<float>(t.min.y), static_cast<float>(t.max.x),
                   static_cast<float>(t.max.y)};
  p.terrain_texel = {static_cast<float>(texel.x), static_cast<float>(texel.y), static_cast<float>(1.0 / texel.x),
                     static_cast<float>(1.0 / texel.y)};
  p.terrain_dims = {t.nx, t.nz, 0u, 0u};
  p.terrain_step = static_cast<float>(kTerrainStepTexels * tau);
  p.terrain_tolerance = static_cast<float>(kTerrainToleranceTexels * tau);
  // The lift clears float rounding: of a height of magnitude `top` (6e-8 top, 8 times over), and
  // of a horizontal position of magnitude `reach` on the steepest slope of the map (a cliff of
  // slope 100 turns a 3e-8 m error in x into 3e-6 m in height).
  p.terrain_eps = static_cast<float>(kTerrainEpsTexels * tau + 5e-7 * top + 4.0 * 6e-8 * reach * slope);
}

void check_dt_cap(double seconds) {
  if (!(seconds > 0.0 && seconds <= kDtMax))
    throw std::invalid_argument("set_dt_cap: " + std::to_string(seconds) + " s (allowed: (0, " +
                                std::to_string(kDtMax) + "] s)");
}

}  // namespace fluid
