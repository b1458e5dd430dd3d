// cpu_backend.cpp - the double-precision reference of every pass of the plan.
//
// Each pass below does what its shader in shaders_hlsl/ does, in the same order and over the
// same buffers, but in double and sequentially where the GPU uses atomics (so ranks within a
// cell follow particle order here, and may be any permutation on a GPU).
#include "fluid/cpu_backend.h"
#include "fluid/policy.h"

#include "fluid/collision.h"
#include "fluid/kernels.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#if defined(_OPENMP)
#include <omp.h>
#endif

namespace fluid {

namespace {

template <class T>
void fit(std::vector<T>& v, std::size_t n, const char* what) {
  if (v.empty()) {
    v.assign(n, T{});
  } else if (v.size() != n) {
    throw std::invalid_argument(std::string("set_state: buffer '") + what + "' has " + std::to_string(v.size()) +
                                " elements, the plan needs " + std::to_string(n));
  }
}

}  // namespace

CpuBackend::CpuBackend(Plan plan) : plan_(std::move(plan)) {
  for (const auto& p : plan_.passes) timings_.push_back({p.name, 0.0, 0});
  timings_.push_back({"surface_extract", 0.0, 0});  // the reference extraction, when asked for
  set_state(State{});
}

std::string CpuBackend::device_name() const {
  // The threads its loops run on: OpenMP's (OMP_NUM_THREADS), or one in a build without OpenMP.
#if defined(_OPENMP)
  const int threads = omp_get_max_threads();
#else
  const int threads = 1;
#endif
  return "CPU reference (double, " + std::to_string(std::max(1, threads)) + (threads == 1 ? " thread)" : " threads)");
}

void CpuBackend::set_state(const State& s) {
  state_ = s;
  const std::size_t n = plan_.n_particles;
  if (state_.particles.size() > n)
    throw std::invalid_argument("set_state: " + std::to_string(state_.particles.size()) +
                                " particles exceed the plan's capacity of " + std::to_string(n));
  if (state_.step.n_active > state_.particles.size())
    throw std::invalid_argument("set_state: n_active " + std::to_string(state_.step.n_active) +
                                " exceeds the particles given");
  state_.particles.resize(n);  // unused slots wait for emitters
  // Every other array to its resource's elements in this plan (the neighbour record: its uints).
  for_each_array(
      [&](ResourceId id, auto& v) {
        if (id == ResourceId::Particles) return;
        const ResourceSpec& r = resource_spec(id);
        fit(v, resource_count(plan_, r.count) * r.element_size / device_element_size(v), r.name);
      },
      state_);
}

Snapshot CpuBackend::snapshot() {
  const auto live = static_cast<std::ptrdiff_t>(state_.step.n_active);
  return {{state_.particles.begin(), state_.particles.begin() + live},
          {state_.density.begin(), state_.density.begin() + live},
          {state_.pressure.begin(), state_.pressure.begin() + live},
          state_.step};
}

SurfaceMesh CpuBackend::extract_surface() {
  const auto t0 = std::chrono::steady_clock::now();
  const auto live = static_cast<std::ptrdiff_t>(state_.step.n_active);
  const std::vector<Particle> particles(state_.particles.begin(), state_.particles.begin() + live);
  SurfaceMesh mesh = fluid::extract_surface(plan_.scene, particles, plan_.scene.surface.cell_ratio);
  PassTiming& t = timings_.back();  // "surface_extract", after the step's passes
  t.total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  t.runs += 1;
  return mesh;
}

void CpuBackend::emit(const std::vector<Particle>& fresh) {
  if (state_.step.n_active + fresh.size() > state_.particles.size())
    throw std::length_error("emit: " + std::to_string(fresh.size()) + " particles do not fit the capacity of " +
                            std::to_string(state_.particles.size()) + " (" + std::to_string(state_.step.n_active) +
                            " live)");
  std::copy(fresh.begin(), fresh.end(), state_.particles.begin() + state_.step.n_active);
  state_.step.n_active += static_cast<std::uint32_t>(fresh.size());
}

void CpuBackend::reset_timings() {
  for (auto& t : timings_) t.total_ms = 0.0, t.runs = 0;
}

void CpuBackend::run_passes(std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end && i < plan_.passes.size(); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    run_pass(plan_.passes[i]);
    const auto t1 = std::chrono::steady_clock::now();
    timings_[i].total_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
    timings_[i].runs += 1;
  }
}

StepScalars CpuBackend::step() {
  run_passes(0, plan_.passes.size());
  return state_.step;
}

void CpuBackend::run_pass(const PassDesc& pass) {
  switch (pass.shader) {
    case ShaderId::GridClear: return grid_clear();
    case ShaderId::GridCount: return grid_count();
    case ShaderId::ScanLocal: return scan_local();
    case ShaderId::ScanBlocks: return scan_blocks();
    case ShaderId::ScanAdd: return scan_add();
    case ShaderId::GridScatter: return grid_scatter();
    case ShaderId::GridOrder: return grid_order();
    case ShaderId::Density: return density();
    case ShaderId::BoundaryPressure: return boundary_pressure();
    case ShaderId::ParticleNormals: return particle_normals();
    case ShaderId::Forces:
    case ShaderId::ForcesInviscid:
    case ShaderId::ForcesTension:
    case ShaderId::ForcesTensionInviscid: return forces();
    case ShaderId::Timestep: return timestep();
    case ShaderId::Integrate: return integrate();
    case ShaderId::WallCollision: return wall_collision();
    case ShaderId::TerrainCollision: return terrain_collision();
    // The surface passes are the GPU's way to the mesh; the reference computes the same mesh
    // directly (extract_surface, surface.cpp).
    case ShaderId::SurfaceClear:
    case ShaderId::SurfaceMark:
    case ShaderId::SurfaceScanLocal:
    case ShaderId::SurfaceScanBlocks:
    case ShaderId::SurfaceScanAdd:
    case ShaderId::SurfaceCompact:
    case ShaderId::SurfaceField:
    case ShaderId::SurfaceClassify:
    case ShaderId::SurfaceGenerate:
    case ShaderId::SurfacePoints:
    case ShaderId::SurfaceGeometry:
    case ShaderId::SurfaceShade: break;
  }
  throw std::logic_error("cpu backend: pass '" + pass.name + "' is not one of the step's passes");
}

// Particles are inside the domain after wall collision; the clamping keeps a NaN or a stray one
// in a valid cell rather than out of bounds (Grid::cell_of).
std::uint32_t CpuBackend::cell_index(const glm::dvec3& x) const { return plan_.grid.cell_of(x); }

glm::ivec3 CpuBackend::cell_coords(const glm::dvec3& x) const {
  const Grid& g = plan_.grid;
  const std::uint32_t c = cell_index(x);
  return {static_cast<int>(c % g.dims.x), static_cast<int>((c / g.dims.x) % g.dims.y),
          static_cast<int>(c / (g.dims.x * g.dims.y))};
}

// ---- grid build by counting sort --------------------------------------------------------------

void CpuBackend::grid_clear() {
  std::fill(state_.cell_count.begin(), state_.cell_count.end(), 0u);
  state_.step.max_speed = 0.0;
  state_.step.max_accel = 0.0;
}

void CpuBackend::grid_count() {
  for (std::size_t i = 0; i < state_.step.n_active; ++i) {
    const std::uint32_t c = cell_index(state_.particles[i].position);
    state_.cell_of[i] = c;
    state_.rank[i] = state_.cell_count[c]++;
  }
}

void CpuBackend::scan_local() {
  const std::size_t cells = state_.cell_count.size();
  for (std::size_t b = 0; b < state_.block_sums.size(); ++b) {
    std::uint32_t sum = 0;
    for (std::size_t i = b * FLUID_SCAN_BLOCK; i < std::min(cells, (b + 1) * FLUID_SCAN_BLOCK); ++i) {
      state_.cell_start[i] = sum;
      sum += state_.cell_count[i];
    }
    state_.block_sums[b] = sum;
  }
}

void CpuBackend::scan_blocks() {
  std::uint32_t sum = 0;
  for (auto& s : state_.block_sums) {
    const std::uint32_t v = s;
    s = sum;
    sum += v;
  }
}

void CpuBackend::scan_add() {
  for (std::size_t i = 0; i < state_.cell_start.size(); ++i)
    state_.cell_start[i] += state_.block_sums[i / FLUID_SCAN_BLOCK];
}

void CpuBackend::grid_scatter() {
  for (std::size_t i = 0; i < state_.step.n_active; ++i)
    state_.sorted[state_.cell_start[state_.cell_of[i]] + state_.rank[i]] = state_.particles[i];
}

// Each cell's particles by id, as the GPU's grid_order (up to FLUID_MAX_ORDERED in a cell).
void CpuBackend::grid_order() {
  for (std::size_t c = 0; c < state_.cell_count.size(); ++c) {
    const std::uint32_t count = state_.cell_count[c];
    if (count < 2 || count > FLUID_MAX_ORDERED) continue;
    const auto first = state_.sorted.begin() + state_.cell_start[c];
    std::sort(first, first + count, [](const Particle& a, const Particle& b) { return a.id < b.id; });
  }
}

template <class F>
void CpuBackend::for_cells(const glm::dvec3& x, F&& f) const {
  const Grid& g = plan_.grid;
  const glm::ivec3 c = cell_coords(x);
  const int cx = c.x, cy = c.y, cz = c.z;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = cx + dx, ny = cy + dy, nz = cz + dz;
        if (nx < 0 || ny < 0 || nz < 0 || nx >= static_cast<int>(g.dims.x) || ny >= static_cast<int>(g.dims.y) ||
            nz >= static_cast<int>(g.dims.z))
          continue;
        f(static_cast<std::uint32_t>(nx + g.dims.x * (ny + g.dims.y * nz)));
      }
}

template <class F>
void CpuBackend::for_neighbours(const glm::dvec3& x, F&& f) const {
  for_cells(x, [&](std::uint32_t n) {
    const std::uint32_t start = state_.cell_start[n], end = start + state_.cell_count[n];
    for (std::uint32_t j = start; j < end; ++j) f(j);
  });
}

template <class F>
void CpuBackend::for_boundary(const glm::dvec3& x, F&& f) const {
  const BoundarySamples& b = plan_.boundary;
  if (b.empty()) return;
  for_cells(x, [&](std::uint32_t n) {
    const std::uint32_t start = b.cell_start[n], end = start + b.cell_count[n];
    for (std::uint32_t j = start; j < end; ++j) f(j);
  });
}

// ---- SPH ---------------------------------------------------------------------------------------

// rho_i = sum_j m W(x_i - x_j, h) + sum_b m W(x_i - x_b, h), p_i = k (rho_i - rho_0)   (docs/method.md
// §1, eq. 12), W = W_poly6 (the paper's) or W_cubic (the conservative pressure force's,
// Scene::density_kernel), the second sum over the boundary samples (boundary.h), with negative p
// clamped to 0 when fluid.clamp_negative_pressure is set.
void CpuBackend::density() {
  const Scene& sc = plan_.scene;
  const double h = sc.h(), m = sc.particle_mass();
  const kernels::DensityKernel kernel = sc.density_kernel();
  const auto n = static_cast<std::int64_t>(state_.step.n_active);
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    const glm::dvec3 xi = state_.sorted[i].position;
    double rho = 0.0;
    for_neighbours(xi, [&](std::uint32_t j) {
      const glm::dvec3 r = xi - state_.sorted[j].position;
      rho += m * kernels::density_kernel(kernel, glm::dot(r, r), h);
    });
    record_neighbours(static_cast<std::uint32_t>(i));
    double boundary = 0.0;  // summed apart, as the shader does
    for_boundary(xi, [&](std::uint32_t b) {
      const glm::dvec3 r = xi - plan_.boundary.positions[b];
      boundary += m * kernels::density_kernel(kernel, glm::dot(r, r), h);
    });
    rho += boundary;
    state_.density[i] = rho;
    const double excess = rho - sc.fluid.rest_density;
    state_.pressure[i] = sc.fluid.stiffness * (sc.fluid.clamp_negative_pressure ? std::max(excess, 0.0) : excess);
  }
}

// The record of sorted[i]'s neighbours j != i within h that the GPU passes after the density
// read (interop.h): for each of its nine neighbour rows, the cells x - 1 .. x + 1 around its cell
// at (y + dy, z + dz), a mask with bit k for the row's candidate cell_start[first cell] + k, two
// uints a row. A row of more than FLUID_ROW_CANDIDATES candidates marks the record unlisted.
void CpuBackend::record_neighbours(std::uint32_t i) {
  const Grid& g = plan_.grid;
  const double h = plan_.scene.h();
  const glm::dvec3 xi = state_.sorted[i].position;
  const glm::ivec3 c = cell_coords(xi);
  const int cx = c.x, cy = c.y, cz = c.z;
  std::uint32_t* const masks = &state_.neighbours[std::size_t(i) * 4 * FLUID_NEIGHBOUR_TEXELS];
  std::fill(masks, masks + 4 * FLUID_NEIGHBOUR_TEXELS, 0u);
  std::uint32_t listed = 0;
  bool unlisted = false;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy) {
      const int ny = cy + dy, nz = cz + dz;
      if (ny < 0 || nz < 0 || ny >= static_cast<int>(g.dims.y) || nz >= static_cast<int>(g.dims.z)) continue;
      const std::uint32_t row = g.dims.x * (ny + g.dims.y * nz);
      const std::uint32_t first = row + std::max(cx - 1, 0);
      const std::uint32_t last = row + std::min(cx + 1, static_cast<int>(g.dims.x) - 1);
      const std::uint32_t start = state_.cell_start[first], end = state_.cell_start[last] + state_.cell_count[last];
      unlisted = unlisted || end - start > FLUID_ROW_CANDIDATES;
      const int r = 3 * (dz + 1) + (dy + 1);
      for (std::uint32_t j = start; j < end; ++j) {
        const glm::dvec3 d = xi - state_.sorted[j].position;
        if (j == i || glm::dot(d, d) >= h * h) continue;
        ++listed;
        const std::uint32_t k = j - start;
        if (k < FLUID_ROW_CANDIDATES) masks[2 * r + k / 32] |= 1u << (k % 32);
      }
    }
  state_.neighbour_count[i] = listed | (unlisted ? FLUID_NEIGHBOURS_UNLISTED : 0u);
}

// The boundary samples' pressure, interpolated from the liquid around each (Adami et al. 2012,
// eq. 27, for a wall at rest): p_b = (sum_j p_j W_bj + g . sum_j rho_j (x_b - x_j) W_bj) / sum_j W_bj,
// W the density kernel, clamped like p; 0 where no liquid is within h.
void CpuBackend::boundary_pressure() {
  const Scene& sc = plan_.scene;
  const double h = sc.h();
  const kernels::DensityKernel kernel = sc.density_kernel();
  const auto nb = static_cast<std::int64_t>(plan_.boundary.positions.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t b = 0; b < nb; ++b) {
    const glm::dvec3 xb = plan_.boundary.positions[b];
    double sw = 0.0, sp = 0.0, sg = 0.0;
    for_neighbours(xb, [&](std::uint32_t j) {
      const glm::dvec3 r = xb - state_.sorted[j].position;
      const double w = kernels::density_kernel(kernel, glm::dot(r, r), h);
      sw += w;
      sp += state_.pressure[j] * w;
      sg += state_.density[j] * glm::dot(sc.gravity, r) * w;
    });
    double p = sw > 0.0 ? (sp + sg) / sw : 0.0;
    if (sc.fluid.clamp_negative_pressure) p = std::max(p, 0.0);
    state_.boundary_pressure[b] = p;
  }
}

// n_i = h sum_j m / rho_j grad W(x_i - x_j) (Akinci et al. 2013, eq. 6), grad W the pressure
// force's: the surface tension's normal, zero inside the liquid, |n| ~ 1 at its surface.
void CpuBackend::particle_normals() {
  const Scene& sc = plan_.scene;
  const double h = sc.h(), m = sc.particle_mass();
  const kernels::DensityKernel kernel = sc.density_kernel();
  const auto n = static_cast<std::int64_t>(state_.step.n_active);
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    const glm::dvec3 xi = state_.sorted[i].position;
    glm::dvec3 sum(0.0);
    for_neighbours(xi, [&](std::uint32_t j) {
      sum += m / state_.density[j] * kernels::pressure_grad(kernel, xi - state_.sorted[j].position, h);
    });
    state_.particle_normal[i] = h * sum;
  }
}

// f_i^p = -rho_i sum_j m (p_i / rho_i^2 + p_j / rho_j^2) grad W_cubic  (conservative, the default)
//      or -sum_j m (p_i + p_j) / (2 rho_j) grad W_spiky                  (eq. 11, the paper's)
// f_i^v = mu sum_j m (v_j - v_i) / rho_j lap W_visc                       (eq. 14)
//        - rho_i sum_j m Pi_ij grad W, Pi_ij = -alpha c_s mu_ij / rho_ij where v_ij . r_ij < 0,
//          mu_ij = (h/2) v_ij . r_ij / (r^2 + 0.01 (h/2)^2), rho_ij = (rho_i + rho_j) / 2
//          (Monaghan 1992's artificial viscosity, grad W the pressure force's, liquid pairs only)
// and the same sums over the boundary samples b at their pressure p_b (boundary_pressure) and
// rho_b = rho_0 + p_b / k, with the friction mu_b in place of mu and the wall at rest (v_b = 0);
// with surface tension gamma and adhesion beta (Akinci et al. 2013), per unit mass
// -gamma sum_j K_ij (m C(r) r / |r| + n_i - n_j), K_ij = 2 rho_0 / (rho_i + rho_j), and
// -beta sum_b m A(r) r / |r|
// a_i = (f_i^p + f_i^v) / rho_i + g
void CpuBackend::forces() {
  const Scene& sc = plan_.scene;
  const double h = sc.h(), m = sc.particle_mass(), mu = sc.fluid.viscosity, mu_b = sc.boundary.viscosity;
  const double rho0 = sc.fluid.rest_density, k = sc.fluid.stiffness;
  const double gamma = sc.fluid.surface_tension, beta = sc.boundary.adhesion;
  const double alpha = sc.fluid.artificial_viscosity, cs = std::sqrt(k), hs = 0.5 * h;
  const bool paper = sc.fluid.pressure_force == PressureForce::Paper;
  const kernels::DensityKernel kernel = sc.density_kernel();
  const auto n = static_cast<std::int64_t>(state_.step.n_active);
  double max_speed = 0.0, max_accel = 0.0;
#pragma omp parallel for schedule(static) reduction(max : max_speed, max_accel)
  for (std::int64_t i = 0; i < n; ++i) {
    const Particle& pi = state_.sorted[i];
    const double rho_i = state_.density[i], p_i = state_.pressure[i];
    glm::dvec3 fp(0.0), fv(0.0), ft(0.0);  // ft: surface tension and adhesion, per unit mass
    // The pressure term of one pair, a neighbour or a boundary sample j at (rho_j, p_j), with
    // grad = grad W(r), the pressure force's kernel.
    const auto pressure_pair = [&](const glm::dvec3& grad, double rho_j, double p_j) -> glm::dvec3 {
      if (paper) return -(m * (p_i + p_j) / (2.0 * rho_j) * grad);
      return -(m * rho_i * (p_i / (rho_i * rho_i) + p_j / (rho_j * rho_j)) * grad);
    };
    for_neighbours(pi.position, [&](std::uint32_t j) {
      if (j == static_cast<std::uint32_t>(i)) return;
      const glm::dvec3 r = pi.position - state_.sorted[j].position;
      const double len = glm::length(r);
      if (len >= h) return;
      const double rho_j = state_.density[j];
      const glm::dvec3 grad = kernels::pressure_grad(kernel, r, h);
      fp += pressure_pair(grad, rho_j, state_.pressure[j]);
      if (mu > 0.0) fv += mu * m * (state_.sorted[j].velocity - pi.velocity) / rho_j * kernels::visc_lap(len, h);
      const double vr = glm::dot(pi.velocity - state_.sorted[j].velocity, r);
      if (alpha > 0.0 && vr < 0.0) {
        const double mu_ij = hs * vr / (len * len + 0.01 * hs * hs);
        const double pi_ij = -alpha * cs * mu_ij / (0.5 * (rho_i + rho_j));
        fv -= rho_i * m * pi_ij * grad;
      }
      if (gamma > 0.0 && len > 0.0) {
        // Akinci et al. 2013, eq. 1-5: K_ij (F_cohesion + F_curvature) / m_i
        const double kij = 2.0 * rho0 / (rho_i + rho_j);
        ft -= kij * gamma *
              (m * kernels::cohesion(len, h) * (r / len) + state_.particle_normal[i] - state_.particle_normal[j]);
      }
    });
    glm::dvec3 fb(0.0);  // the boundary's, summed apart as the shader does
    for_boundary(pi.position, [&](std::uint32_t b) {
      const glm::dvec3 r = pi.position - plan_.boundary.positions[b];
      const double len = glm::length(r);
      if (len >= h) return;
      const double p_b = state_.boundary_pressure[b], rho_b = rho0 + p_b / k;
      fb += pressure_pair(kernels::pressure_grad(kernel, r, h), rho_b, p_b);
      if (mu_b > 0.0) fb -= mu_b * m * pi.velocity / rho_b * kernels::visc_lap(len, h);
      if (beta > 0.0 && len > 0.0) ft -= beta * m * kernels::adhesion(len, h) * (r / len);  // eq. 7, Psi_b = m
    });
    const glm::dvec3 a = (fp + fv + fb) / rho_i + ft + sc.gravity;
    state_.accel[i] = a;
    // std::max would drop a NaN: a non-finite value counts as infinite, so that it reaches dt.
    const double speed = glm::length(pi.velocity), amag = glm::length(a);
    max_speed = std::max(max_speed, std::isfinite(speed) ? speed : INFINITY);
    max_accel = std::max(max_accel, std::isfinite(amag) ? amag : INFINITY);
  }
  state_.step.max_speed = std::max(state_.step.max_speed, max_speed);
  state_.step.max_accel = std::max(state_.step.max_accel, max_accel);
}

// dt = time.dt, or min(cfl h / (c_s + |v|max), cfl sqrt(h / |a|max), lambda_v h^2 rho_0 / mu, dt_max)
void CpuBackend::timestep() {
  const Scene& sc = plan_.scene;
  if (sc.time.dt) {
    state_.step.dt = *sc.time.dt;
    return;
  }
  const double h = sc.h(), lambda = sc.time.cfl;
  double dt = std::min(kDtMax, lambda * h / (std::sqrt(sc.fluid.stiffness) + state_.step.max_speed));
  if (state_.step.max_accel > 0.0) dt = std::min(dt, lambda * std::sqrt(h / state_.step.max_accel));
  const double mu = std::max(sc.fluid.viscosity, sc.boundary.viscosity);  // the liquid's, the boundary's friction
  if (mu > 0.0) dt = std::min(dt, kViscLambda * h * h * sc.fluid.rest_density / mu);
  state_.step.dt = dt;
}

// Semi-implicit (symplectic) Euler: v += a dt, then x += v dt; the result keeps the cell order.
void CpuBackend::integrate() {
  const double dt = state_.step.dt;
  const auto n = static_cast<std::int64_t>(state_.step.n_active);
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    Particle p = state_.sorted[i];
    p.velocity += state_.accel[i] * dt;
    p.position += p.velocity * dt;
    state_.particles[i] = p;
  }
}

// Reflection off the box walls (docs/method.md §2 with the wall as the surface): for a wall with
// inward normal n crossed at C, x' = x + c ((C - x) . n) n and v' = v - c (v . n) n if v . n < 0.
void CpuBackend::wall_collision() {
  const Scene& sc = plan_.scene;
  const double c = sc.collision_coefficient;
  const glm::dvec3 lo = sc.domain.min, hi = sc.domain.max;
  for (std::size_t i = 0; i < state_.step.n_active; ++i) {
    Particle& p = state_.particles[i];
    for (int a = 0; a < 3; ++a) {
      if (p.position[a] < lo[a]) {
        p.position[a] += c * (lo[a] - p.position[a]);
        if (p.velocity[a] < 0.0) p.velocity[a] -= c * p.velocity[a];
      } else if (p.position[a] > hi[a]) {
        p.position[a] += c * (hi[a] - p.position[a]);
        if (p.velocity[a] > 0.0) p.velocity[a] -= c * p.velocity[a];
      }
      // An elastic bounce can overshoot the opposite wall in a box thinner than one step's travel.
      p.position[a] = std::clamp(p.position[a], lo[a], hi[a]);
    }
  }
}

// Collision with the height map (docs/method.md §2), as shaders_hlsl/terrain_collision.hlsl; the
// search and the reflection are in collision.cpp. A is the particle's position before the step.
void CpuBackend::terrain_collision() {
  const Scene& sc = plan_.scene;
  const double tau = std::min(plan_.terrain.texel().x, plan_.terrain.texel().y);
  const TerrainCollision k{kTerrainStepTexels * tau, kTerrainToleranceTexels * tau, plan_.params.terrain_eps,
                           sc.collision_coefficient, sc.domain};
  const auto n = static_cast<std::int64_t>(state_.step.n_active);
#pragma omp parallel for schedule(dynamic, 256)
  for (std::int64_t i = 0; i < n; ++i)
    collide_with_terrain(plan_.terrain, k, state_.sorted[i].position, state_.particles[i]);
}

}  // namespace fluid
