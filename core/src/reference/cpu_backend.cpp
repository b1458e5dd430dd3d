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
#include <cstring>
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

CpuBackend::CpuBackend(Plan plan) : plan_(std::move(plan)), dt_cap_(kDtMax) {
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

std::vector<double> CpuBackend::warm_starts() {
  if (!plan_.has_dfsph()) return {};
  const auto live = static_cast<std::ptrdiff_t>(state_.step.n_active);
  return {state_.dfsph_warm.begin(), state_.dfsph_warm.begin() + 2 * live};
}

SurfaceMesh CpuBackend::extract_surface() {
  const auto t0 = std::chrono::steady_clock::now();
  const auto live = static_cast<std::ptrdiff_t>(state_.step.n_active);
  const std::vector<Particle> particles(state_.particles.begin(), state_.particles.begin() + live);
  SurfaceMesh mesh = fluid::extract_surface(plan_.scene, particles, plan_.scene.surface.cell_ratio);
  smooth_mesh(mesh, plan_.scene.surface.mesh_smoothing);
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

// One step: the passes in the plan's order, each DFSPH solve's iterations unrolled (the ones
// after its convergence dispatch nothing); a pass's time summed over its runs, counted once a step.
StepScalars CpuBackend::step() {
  for (std::size_t i : plan_.step_sequence()) {
    const auto t0 = std::chrono::steady_clock::now();
    run_pass(plan_.passes[i]);
    timings_[i].total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  for (std::size_t i = 0; i < plan_.passes.size(); ++i) timings_[i].runs += 1;
  return state_.step;
}

void CpuBackend::run_pass(const PassDesc& pass) {
  // An indirect dispatch of a solve that has converged dispatches nothing (dfsph_check.hlsl).
  if (pass.domain == Domain::SolveParticles && solve().dispatch.x == 0) return;
  if (pass.domain == Domain::SolveCheck && solve().check.x == 0) return;
  if (pass.domain == Domain::SolveCells && solve().cells.x == 0) return;
  switch (pass.shader) {
    case ShaderId::DfsphFactor: return dfsph_factor();
    case ShaderId::DfsphAccel: return dfsph_accel(0);
    case ShaderId::DfsphDivergenceAccel: return dfsph_accel(3);
    case ShaderId::DfsphDivergenceApply: return dfsph_accel(1);
    case ShaderId::DfsphIntegrate: return dfsph_accel(2);
    case ShaderId::DfsphDivergenceUpdate: return dfsph_update(true);
    case ShaderId::DfsphDensityUpdate: return dfsph_update(false);
    case ShaderId::DfsphDivergenceCheck: return dfsph_check(true);
    case ShaderId::DfsphDensityCheck: return dfsph_check(false);
    case ShaderId::DfsphDensityInit: return dfsph_density_init();
    case ShaderId::DfsphBoundary: return dfsph_boundary(false);
    case ShaderId::DfsphDivergenceBoundary: return dfsph_boundary(true);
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
    case ShaderId::ForcesTensionInviscid:
    case ShaderId::ForcesDfsph:
    case ShaderId::ForcesDfsphInviscid:
    case ShaderId::ForcesDfsphTension:
    case ShaderId::ForcesDfsphTensionInviscid: return forces();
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
    case ShaderId::SurfaceAnisotropy:
    case ShaderId::SurfaceFieldAnisotropic:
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
// DFSPH: no pressure terms and no artificial viscosity, the divergence solve's velocities, rho_b =
// rho_0, and XSPH's smoothing (c / dt') sum_j m (v_j - v_i) / rho_j W_cubic added to a_i but not to
// |a|max (c = fluid.xsph, dt' the last step's dt; forces.hlsl says why); and the density's rate of
// change D_i = V sum_j (v_i - v_j) . grad W_ij + v_i . G_i into dfsph_source (dfsph_density_init).
void CpuBackend::forces() {
  const Scene& sc = plan_.scene;
  const double h = sc.h(), m = sc.particle_mass(), mu = sc.fluid.viscosity, mu_b = sc.boundary.viscosity;
  const double rho0 = sc.fluid.rest_density, k = sc.fluid.stiffness, V = m / rho0;
  const double gamma = sc.fluid.surface_tension, beta = sc.boundary.adhesion;
  const double alpha = sc.fluid.artificial_viscosity, cs = std::sqrt(k), hs = 0.5 * h;
  const bool paper = sc.fluid.pressure_force == PressureForce::Paper;
  const bool dfsph = plan_.has_dfsph();  // no pressure terms, the divergence solve's velocities
  const kernels::DensityKernel kernel = sc.density_kernel();
  const auto n = static_cast<std::int64_t>(state_.step.n_active);
  const auto velocity = [&](std::size_t j) { return dfsph ? state_.dfsph_velocity[j] : state_.sorted[j].velocity; };
  const double xsph = dfsph ? sc.fluid.xsph / divergence_dt() : 0.0;  // c / dt'
  double max_speed = 0.0, max_accel = 0.0;
#pragma omp parallel for schedule(static) reduction(max : max_speed, max_accel)
  for (std::int64_t i = 0; i < n; ++i) {
    Particle pi = state_.sorted[i];
    pi.velocity = velocity(static_cast<std::size_t>(i));
    const double rho_i = state_.density[i], p_i = state_.pressure[i];
    glm::dvec3 fp(0.0), fv(0.0), ft(0.0);  // ft: surface tension and adhesion, per unit mass
    glm::dvec3 fx(0.0);                    // DFSPH: XSPH's smoothing (not in |a|max: forces.hlsl)
    double div = 0.0;                      // DFSPH: sum_j (v_i - v_j) . grad W_ij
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
      const glm::dvec3 grad = kernels::pressure_grad(kernel, r, h), vj = velocity(j);
      if (!dfsph) fp += pressure_pair(grad, rho_j, state_.pressure[j]);
      if (dfsph) div += glm::dot(pi.velocity - vj, kernels::cubic_grad(r, h));
      if (xsph > 0.0) fx += rho_i * xsph * m * (vj - pi.velocity) / rho_j * kernels::cubic(len, h);
      if (mu > 0.0) fv += mu * m * (vj - pi.velocity) / rho_j * kernels::visc_lap(len, h);
      const double vr = glm::dot(pi.velocity - vj, r);
      if (!dfsph && alpha > 0.0 && vr < 0.0) {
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
      const double p_b = dfsph ? 0.0 : state_.boundary_pressure[b], rho_b = rho0 + p_b / k;
      if (!dfsph) fb += pressure_pair(kernels::pressure_grad(kernel, r, h), rho_b, p_b);
      if (mu_b > 0.0) fb -= mu_b * m * pi.velocity / rho_b * kernels::visc_lap(len, h);
      if (beta > 0.0 && len > 0.0) ft -= beta * m * kernels::adhesion(len, h) * (r / len);  // eq. 7, Psi_b = m
    });
    const glm::dvec3 a = (fp + fv + fb) / rho_i + ft + sc.gravity;
    state_.accel[i] = a + fx / rho_i;
    if (dfsph) state_.dfsph_source[i] = V * div + glm::dot(pi.velocity, state_.dfsph_boundary_grad[i]);
    // std::max would drop a NaN: a non-finite value counts as infinite, so that it reaches dt.
    const double speed = glm::length(pi.velocity), amag = glm::length(a);
    max_speed = std::max(max_speed, std::isfinite(speed) ? speed : INFINITY);
    max_accel = std::max(max_accel, std::isfinite(amag) ? amag : INFINITY);
  }
  state_.step.max_speed = std::max(state_.step.max_speed, max_speed);
  state_.step.max_accel = std::max(state_.step.max_accel, max_accel);
}

// dt = time.dt, or min(cfl h / (c_s + |v|max), cfl sqrt(h / |a|max), lambda_v h^2 rho_0 / mu, dt_max)
// DFSPH: dt = min(cfl 0.4 l / (|v|max + dt' |a|max), sqrt(eta l / |a|max), the viscous bound, the
// tension bound, dt_max), dt' the last step's dt (dt_max before the first), eta the density tolerance. The binding
// bound goes to dt_bound.
void CpuBackend::timestep() {
  const Scene& sc = plan_.scene;
  StepScalars& st = state_.step;
  if (sc.time.dt) {
    st.dt = *sc.time.dt;
    st.dt_bound = FLUID_DT_FIXED;
    return;
  }
  const double h = sc.h(), lambda = sc.time.cfl;
  double dt = dt_cap_;
  std::uint32_t bound = FLUID_DT_MAX;
  const auto bound_by = [&](double b, std::uint32_t which) {
    if (b < dt) dt = b, bound = which;
  };
  if (plan_.has_dfsph()) {
    const double speed = st.max_speed + divergence_dt() * st.max_accel;
    if (speed > 0.0) bound_by(lambda * 0.4 * sc.fluid.spacing / speed, FLUID_DT_CFL);
    if (st.max_accel > 0.0)
      bound_by(std::sqrt(sc.fluid.density_error * sc.fluid.spacing / st.max_accel), FLUID_DT_FORCE);
    const double tension = tension_dt_bound(sc);
    if (tension > 0.0) bound_by(tension, FLUID_DT_TENSION);
  } else {
    bound_by(lambda * h / (std::sqrt(sc.fluid.stiffness) + st.max_speed), FLUID_DT_CFL);
    if (st.max_accel > 0.0) bound_by(lambda * std::sqrt(h / st.max_accel), FLUID_DT_FORCE);
  }
  const double mu = std::max(sc.fluid.viscosity, sc.boundary.viscosity);  // the liquid's, the boundary's friction
  if (mu > 0.0) bound_by(kViscLambda * h * h * sc.fluid.rest_density / mu, FLUID_DT_VISCOUS);
  st.dt = dt;
  st.dt_bound = bound;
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

// ---- DFSPH (docs/method.md, "DFSPH"; dfsph_*.hlsl) ------------------------------------------------

gpu::SolveState CpuBackend::solve() const {
  gpu::SolveState s{};
  if (state_.solve.size() * 4 == sizeof s) std::memcpy(&s, state_.solve.data(), sizeof s);
  return s;
}
void CpuBackend::set_solve(const gpu::SolveState& s) { std::memcpy(state_.solve.data(), &s, sizeof s); }

double CpuBackend::divergence_dt() const { return state_.step.dt > 0.0 ? state_.step.dt : dt_cap_; }

void CpuBackend::set_dt_cap(double seconds) {
  check_dt_cap(seconds);
  dt_cap_ = seconds;
}

template <class F>
void CpuBackend::for_liquid_pairs(std::uint32_t i, F&& f) const {
  const double h2 = plan_.scene.h() * plan_.scene.h();
  const glm::dvec3 xi = state_.sorted[i].position;
  for_neighbours(xi, [&](std::uint32_t j) {
    const glm::dvec3 r = xi - state_.sorted[j].position;
    if (j != i && glm::dot(r, r) < h2) f(j, r);
  });
}

template <class F, class G>
void CpuBackend::for_pairs(std::uint32_t i, F&& f, G&& g) const {
  for_liquid_pairs(i, f);
  if (!plan_.scene.boundary.particles) return;
  const double h2 = plan_.scene.h() * plan_.scene.h();
  const glm::dvec3 xi = state_.sorted[i].position;
  for_boundary(xi, [&](std::uint32_t b) {
    const glm::dvec3 r = xi - plan_.boundary.positions[b];
    if (glm::dot(r, r) < h2) g(b, r);
  });
}

namespace {
glm::dvec3 grad_w(const glm::dvec3& r, double h) { return kernels::cubic_grad(r, h); }
std::uint32_t live_groups(std::uint32_t n) { return (n + FLUID_GROUP_PARTICLES - 1) / FLUID_GROUP_PARTICLES; }
gpu::SolveState started_solve(std::uint32_t n, std::uint32_t cells) {
  const std::uint32_t cell_groups = n > 0 ? (cells + FLUID_GROUP_CELLS - 1) / FLUID_GROUP_CELLS : 0u;
  return {{live_groups(n), 1u, 1u, 0u}, {n > 0 ? 1u : 0u, 1u, 1u, 0u}, {cell_groups, 1u, 1u, 0u}, 0u, 0.0f, 0u, 0u};
}
}  // namespace

// alpha_i, the divergence solve's source s_i = max(div_i, 0) (-1 with fewer than
// FLUID_DFSPH_MIN_NEIGHBOURS neighbours: its source 0, its residual left out), the boundary's share
// G_i = V sum_b grad W_ib, and the warm start kappa_i = 0.5 min(warm_i.x, 0.5) / dt.
void CpuBackend::dfsph_factor() {
  const Scene& sc = plan_.scene;
  const double h = sc.h(), V = sc.particle_mass() / sc.fluid.rest_density, dt = divergence_dt();
  const auto n = static_cast<std::int64_t>(state_.step.n_active);
  set_solve(started_solve(state_.step.n_active, plan_.grid.cells()));
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    const glm::dvec3 vi = state_.sorted[i].velocity;
    glm::dvec3 grad(0.0), grad_b(0.0);
    double grad2 = 0.0, div = 0.0;
    std::uint32_t near = state_.neighbour_count[i] & ~FLUID_NEIGHBOURS_UNLISTED;
    for_pairs(
        static_cast<std::uint32_t>(i),
        [&](std::uint32_t j, const glm::dvec3& r) {
          const glm::dvec3 g = V * grad_w(r, h);
          grad += g;
          grad2 += glm::dot(g, g);
          div += glm::dot(vi - state_.sorted[j].velocity, g);
        },
        [&](std::uint32_t, const glm::dvec3& r) {
          ++near;
          grad_b += V * grad_w(r, h);
        });
    const glm::dvec3 total = grad + grad_b;
    const double sum = glm::dot(total, total) + grad2;
    state_.dfsph_factor[i] = sum > 1e-5 ? 1.0 / sum : 0.0;
    state_.dfsph_boundary_grad[i] = grad_b;
    const bool deficient = near < FLUID_DFSPH_MIN_NEIGHBOURS;
    const double s = deficient ? 0.0 : std::max(div + glm::dot(vi, grad_b), 0.0);
    state_.dfsph_source[i] = deficient ? -1.0 : s;
    const std::uint32_t id = state_.sorted[i].id;
    state_.dfsph_kappa[i] = s > 0.0 ? 0.5 * std::min(state_.dfsph_warm[2 * id], 0.5) / dt : 0.0;
  }
}

// a_i = -V sum_j (kappa_i + kappa_j) grad W_ij - V sum_b (kappa_i + kappa_b) grad W_ib (kappa_b:
// dfsph_boundary); variant 0: the density solve's (plus the non-pressure a_i), 3: the divergence solve's, 1: the
// divergence solve's end (v_i + dt a_i, warm_i.x = kappa_i dt), 2: the integration (v_i = v*_i +
// dt a_i, x_i += dt v_i, warm_i.y = kappa_i dt^2).
void CpuBackend::dfsph_accel(int variant) {
  const Scene& sc = plan_.scene;
  const double h = sc.h(), V = sc.particle_mass() / sc.fluid.rest_density;
  const auto n = static_cast<std::int64_t>(state_.step.n_active);
  const double dt_div = divergence_dt(), dt = state_.step.dt;
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    const double ki = state_.dfsph_kappa[i];
    glm::dvec3 a(0.0);
    for_pairs(
        static_cast<std::uint32_t>(i),
        [&](std::uint32_t j, const glm::dvec3& r) { a -= V * (ki + state_.dfsph_kappa[j]) * grad_w(r, h); },
        [&](std::uint32_t b, const glm::dvec3& r) { a -= V * (ki + state_.dfsph_boundary_kappa[b]) * grad_w(r, h); });
    const std::uint32_t id = state_.sorted[i].id;
    if (variant == 1) {
      state_.dfsph_velocity[i] = state_.sorted[i].velocity + dt_div * a;
      state_.dfsph_warm[2 * id] = ki * dt_div;
    } else if (variant == 2) {
      Particle p = state_.sorted[i];
      p.velocity = state_.dfsph_velocity[i] + dt * (state_.accel[i] + a);
      p.position += dt * p.velocity;
      state_.particles[i] = p;
      state_.dfsph_warm[2 * id + 1] = ki * (dt * dt);
      state_.pressure[i] = sc.fluid.rest_density * ki;  // the density solve's pressure (dfsph_accel.hlsl)
    } else if (variant == 3) {
      state_.dfsph_accel[i] = a;
    } else {
      state_.dfsph_accel[i] = a + state_.accel[i];  // with the non-pressure a_i (dfsph_density_init)
    }
  }
}

// One Jacobi update: (A kappa)_i = dt^e (V sum_j (a_i - a_j) . grad W_ij + a_i . G_i),
// kappa_i = max(kappa_i - 0.5 (s_i - (A kappa)_i) alpha_i / dt^e, 0); each group's sum of
// -min(s_i - (A kappa)_i, 0) (the divergence solve's 0 for a deficient particle, its source -1)
// into the partials. The boundary's share is G_i of the factor pass, as dfsph_update.hlsl takes it.
void CpuBackend::dfsph_update(bool divergence) {
  const Scene& sc = plan_.scene;
  const double h = sc.h(), V = sc.particle_mass() / sc.fluid.rest_density;
  const auto n = static_cast<std::int64_t>(state_.step.n_active);
  const double dt_e = divergence ? divergence_dt() : state_.step.dt * state_.step.dt;
  std::vector<double> error(static_cast<std::size_t>(n), 0.0);
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    const glm::dvec3 ai = state_.dfsph_accel[i];
    double ap = 0.0;
    for_liquid_pairs(static_cast<std::uint32_t>(i), [&](std::uint32_t j, const glm::dvec3& r) {
      ap += glm::dot(ai - state_.dfsph_accel[j], grad_w(r, h));
    });
    ap = dt_e * (V * ap + glm::dot(ai, state_.dfsph_boundary_grad[i]));
    const double source = state_.dfsph_source[i];
    const double s = divergence ? -std::max(source, 0.0) : 1.0 - source;
    double residual = std::min(s - ap, 0.0);
    if (divergence && source < 0.0) residual = 0.0;
    state_.dfsph_kappa[i] = std::max(state_.dfsph_kappa[i] - 0.5 * (s - ap) * state_.dfsph_factor[i] / dt_e, 0.0);
    error[static_cast<std::size_t>(i)] = -residual;
  }
  for (std::size_t g = 0; g < live_groups(state_.step.n_active); ++g) {
    double sum = 0.0;
    for (std::size_t i = g * FLUID_GROUP_PARTICLES; i < std::min(error.size(), (g + 1) * FLUID_GROUP_PARTICLES); ++i)
      sum += error[i];
    state_.dfsph_partials[g] = sum;
  }
}

// The mean error over the live particles (the divergence solve's over its dt), and whether the
// solve goes on (dfsph_check.hlsl).
void CpuBackend::dfsph_check(bool divergence) {
  const FluidParams& f = plan_.scene.fluid;
  StepScalars& st = state_.step;
  gpu::SolveState s = solve();
  double total = 0.0;
  for (std::size_t g = 0; g < live_groups(st.n_active); ++g) total += state_.dfsph_partials[g];
  double error = total / std::max<std::uint32_t>(st.n_active, 1);
  if (divergence) error *= divergence_dt();
  const double tolerance = divergence ? f.divergence_error : f.density_error;
  const std::uint32_t least = divergence ? 1u : f.min_iterations;
  s.iteration += 1;
  s.error = static_cast<float>(error);
  // (compared in float, as the shader does, so that both stop after the same iteration)
  if ((static_cast<float>(error) <= static_cast<float>(tolerance) && s.iteration >= least) ||
      s.iteration >= f.max_iterations)
    s.dispatch.x = 0, s.check.x = 0, s.cells.x = 0;
  set_solve(s);
  (divergence ? st.iterations_divergence : st.iterations_density) = s.iteration;
  (divergence ? st.error_divergence : st.error_density) = s.error;
}

// Each boundary sample's kappa from the liquid within h (boundary_pressure.hlsl for DFSPH): kappa_b =
// max((sum_j kappa_j W + g . sum_j rho_j / rho_0 (x_b - x_j) W) / sum_j W, 0), the divergence
// solve's without g; 0 with no liquid near.
void CpuBackend::dfsph_boundary(bool divergence) {
  const Scene& sc = plan_.scene;
  const double h = sc.h();
  const auto nb = static_cast<std::int64_t>(plan_.boundary.positions.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t b = 0; b < nb; ++b) {
    const glm::dvec3 xb = plan_.boundary.positions[b];
    double sw = 0.0, sk = 0.0, sg = 0.0;
    for_neighbours(xb, [&](std::uint32_t j) {
      const glm::dvec3 r = xb - state_.sorted[j].position;
      const double w = kernels::density_kernel(kernels::DensityKernel::Cubic, glm::dot(r, r), h);
      sw += w;
      sk += state_.dfsph_kappa[j] * w;
      if (!divergence) sg += state_.density[j] / sc.fluid.rest_density * glm::dot(sc.gravity, r) * w;
    });
    state_.dfsph_boundary_kappa[b] = std::max(sw > 0.0 ? (sk + sg) / sw : 0.0, 0.0);
  }
}

// The density solve's start without a walk (dfsph_density_init.hlsl): its source rho_i / rho_0 +
// dt D_i (the accelerations' pass carries the non-pressure a_i, so that the updates' residuals are
// rho*'s), the warm start kappa_i = 0.5 min(warm_i.y, 0.00025) / dt^2 where rho_i / rho_0 + dt D_i +
// dt^2 a_i . G_i > 1.
void CpuBackend::dfsph_density_init() {
  const Scene& sc = plan_.scene;
  const double dt = state_.step.dt;
  const auto n = static_cast<std::int64_t>(state_.step.n_active);
  set_solve(started_solve(state_.step.n_active, plan_.grid.cells()));
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    const double source = state_.density[i] / sc.fluid.rest_density + dt * state_.dfsph_source[i];
    state_.dfsph_source[i] = source;
    const double predicted = source + dt * dt * glm::dot(state_.accel[i], state_.dfsph_boundary_grad[i]);
    const std::uint32_t id = state_.sorted[i].id;
    state_.dfsph_kappa[i] = predicted > 1.0 ? 0.5 * std::min(state_.dfsph_warm[2 * id + 1], 0.00025) / (dt * dt) : 0.0;
  }
}

}  // namespace fluid
