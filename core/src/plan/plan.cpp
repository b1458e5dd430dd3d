// plan.cpp - assembles the buffers and the pass list of one SPH time step for a scene.
#include "fluid/plan.h"

#include "fluid/policy.h"
#include "fluid/shader_bindings.h"

#include <glm/common.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fluid {

std::uint32_t Grid::cell_of(const glm::dvec3& x) const {
  const glm::dvec3 c = glm::floor((x - origin) / cell_size);
  const glm::ivec3 max = glm::ivec3(dims) - 1;
  // NaN compares false, so it lands in cell 0; min(c, 1e9) keeps the cast to int defined.
  glm::ivec3 ci(0);
  for (int a = 0; a < 3; ++a) ci[a] = c[a] >= 0.0 ? std::min(static_cast<int>(std::min(c[a], 1e9)), max[a]) : 0;
  return static_cast<std::uint32_t>(ci.x + dims.x * (ci.y + dims.y * ci.z));
}

Grid make_grid(const Scene& scene) {
  Grid g;
  const glm::dvec3 extent = scene.domain.max - scene.domain.min;
  const double h = scene.h();
  // A layer of cells outside each face of the box holds the walls' boundary samples (all within
  // h of their face, boundary.h), so that the liquid's second layer of cells, more than h from
  // every sample, does not walk them, nor the samples its candidates.
  g.origin = scene.domain.min - glm::dvec3(h);
  // Cubic cells of h, as many per axis as cover the domain (the last may reach past its far
  // face). Cells wider than h would hold more candidates that are not neighbours: cells of
  // extent / floor(extent / h), e.g. 0.0417 m at h = 0.04 m for the default run's 0.5 m, cost
  // the neighbour walks 13% more candidates.
  for (int a = 0; a < 3; ++a) {
    g.dims[a] = static_cast<unsigned>(std::max(1.0, std::ceil(extent[a] / h - 1e-9))) + 2u;
  }
  g.cell_size = h;
  return g;
}

namespace {

gpu::float4 f4(const glm::dvec3& v) {
  return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z), 0.0f};
}

gpu::SimParams make_params(const Scene& scene, const Grid& grid, std::uint32_t n) {
  gpu::SimParams p{};
  p.domain_min = f4(scene.domain.min);
  p.domain_max = f4(scene.domain.max);
  p.gravity = f4(scene.gravity);
  p.grid_dims = {grid.dims.x, grid.dims.y, grid.dims.z, grid.cells()};
  p.cell_size = static_cast<float>(grid.cell_size);
  p.grid_origin = f4(grid.origin);
  p.n_particles = n;
  p.n_scan_blocks = grid.scan_blocks();
  set_physics_params(p, scene);
  return p;
}

// The prefix sum's role slots (scan.hlsli): its values, their exclusive prefix, the block totals.
std::vector<RoleBinding> scan_roles(ResourceId in, ResourceId out, ResourceId sums) {
  return {{FLUID_SLOT_SCAN_IN, in}, {FLUID_SLOT_SCAN_OUT, out}, {FLUID_SLOT_SCAN_BLOCK_SUMS, sums}};
}

// The surface extraction (docs/method.md §3) as passes over bricks of FLUID_BRICK^3 corners of the
// surface grid. A corner's field is non-zero only within h of a particle, so only the bricks
// holding such corners (or the lowest corner of a cube with such a corner) are "marked"; the
// work after marking follows the liquid: one group per marked brick, one thread per corner.
// The result equals marching_cubes(surface_field(...)) of surface.cpp, vertex for vertex.
void add_surface(Plan& plan) {
  const Scene& scene = plan.scene;
  try {
    plan.surface_grid = make_surface_grid(scene, scene.surface.cell_ratio);
  } catch (const std::invalid_argument& e) {
    throw SceneError(std::string("surface.cell_ratio: ") + e.what());
  }
  const SurfaceGrid& g = plan.surface_grid;
  for (int a = 0; a < 3; ++a) plan.brick_dims[a] = (g.dims[a] + 1 + FLUID_BRICK - 1) / FLUID_BRICK;
  gpu::SurfaceParams& sp = plan.params.surface;
  sp.origin = {static_cast<float>(g.origin.x), static_cast<float>(g.origin.y), static_cast<float>(g.origin.z),
               static_cast<float>(g.cell)};
  sp.corner_dims = {g.dims.x + 1, g.dims.y + 1, g.dims.z + 1, static_cast<std::uint32_t>(g.corners())};
  sp.brick_dims = {plan.brick_dims.x, plan.brick_dims.y, plan.brick_dims.z, plan.bricks()};
  sp.iso = static_cast<float>(kSurfaceIso);
  sp.volume = static_cast<float>(scene.particle_volume());
  sp.min_t = static_cast<float>(kSurfaceMinT);
  sp.n_scan_blocks = plan.brick_scan_blocks();
  sp.vertex_capacity = initial_vertex_capacity(plan.n_particles);
  sp.triangle_capacity = initial_triangle_capacity(plan.n_particles);
  sp.centre_smoothing = static_cast<float>(scene.surface.centre_smoothing);
  sp.max_stretch = static_cast<float>(scene.surface.max_stretch);

  using B = ResourceId;
  // The grid passes again, on the positions as they are now (the step's grid is from before its
  // integration), so that the field pass can gather its neighbours.
  for (const PassDesc& p : plan.passes) {
    plan.surface_passes.push_back(p);
    plan.surface_passes.back().name = "surface_" + p.name;
    if (p.name == "grid_order") break;
  }
  const auto scan = [&](const std::string& name, ResourceId in, ResourceId out, const std::string& what) {
    constexpr std::uint32_t S = FLUID_SCAN_BLOCK;
    plan.surface_passes.push_back({name + "_local",
                                   ShaderId::SurfaceScanLocal,
                                   S,
                                   Domain::BrickScanBlocks,
                                   {},
                                   "exclusive prefix sum of the " + what + " within blocks of bricks",
                                   scan_roles(in, out, B::ScanSums)});
    plan.surface_passes.push_back({name + "_blocks",
                                   ShaderId::SurfaceScanBlocks,
                                   S,
                                   Domain::Single,
                                   {},
                                   "exclusive prefix sum of the block totals (one group)",
                                   scan_roles(in, out, B::ScanSums)});
    plan.surface_passes.push_back({name + "_add",
                                   ShaderId::SurfaceScanAdd,
                                   FLUID_GROUP_CELLS,
                                   Domain::Bricks,
                                   {},
                                   "add each block's offset",
                                   scan_roles(in, out, B::ScanSums)});
  };
  // The marked bricks' passes: a group a brick, a thread a row of its FLUID_BRICK corners along x
  // (the field pass: two rows).
  constexpr std::uint32_t R = FLUID_GROUP_BRICK_ROWS;
  static_assert(R == FLUID_BRICK * FLUID_BRICK && FLUID_GROUP_BRICK == R * FLUID_BRICK &&
                2 * FLUID_GROUP_BRICK_PAIRS == R);
  // clang-format off
  plan.surface_passes.push_back(
      {"surface_clear", ShaderId::SurfaceClear, FLUID_GROUP_CELLS, Domain::Bricks,
       {},
       "unmark every brick, zero the slots' totals"});
  plan.surface_passes.push_back(
      {"surface_mark", ShaderId::SurfaceMark, FLUID_GROUP_PARTICLES, Domain::Particles,
       {},
       "mark the bricks with a corner within h of the particle, or one cell below such a corner"});
  scan("surface_slots", B::BrickFlags, B::SlotScan, "brick marks");
  plan.surface_passes.push_back(
      {"surface_compact", ShaderId::SurfaceCompact, FLUID_GROUP_CELLS, Domain::Bricks,
       {},
       "list the marked bricks by slot; the indirect arguments", {{FLUID_SLOT_SCAN_OUT, B::SlotScan}}});
  if (scene.surface.anisotropic)
    plan.surface_passes.push_back(
        {"surface_anisotropy", ShaderId::SurfaceAnisotropy, FLUID_GROUP_PARTICLES, Domain::ParticleQuads,
         {},
         "each particle's anisotropic kernel (Yu and Turk 2013): weighted mean and covariance of the particles "
         "within h, Jacobi eigen-decomposition, radii clamped to 1 / max_stretch, centre x + smoothing (mean - x)"});
  if (scene.surface.anisotropic)
    plan.surface_passes.push_back(
        {"surface_field", ShaderId::SurfaceFieldAnisotropic, FLUID_GROUP_BRICK_PAIRS, Domain::MarkedBricks,
         {},
         "phi = sum_j (m / rho_0) a_j W_poly6(q_j), q_j = (x - c_j)^T G_j (x - c_j), each particle's anisotropic "
         "kernel, at each corner of a marked brick, 27-cell gather"});
  else
    plan.surface_passes.push_back(
        {"surface_field", ShaderId::SurfaceField, FLUID_GROUP_BRICK_PAIRS, Domain::MarkedBricks,
         {},
         "phi = sum_j (m / rho_0) W_poly6 at each corner of a marked brick, 27-cell gather"});
  plan.surface_passes.push_back(
      {"surface_classify", ShaderId::SurfaceClassify, R, Domain::MarkedBricks,
       {},
       "per corner: crossed edges (vertices) and its cube's triangles; prefix sum within the brick"});
  scan("surface_bases", B::Totals, B::Bases, "slots' vertex and triangle totals");
  plan.surface_passes.push_back(
      {"surface_generate", ShaderId::SurfaceGenerate, R, Domain::MarkedBricks,
       {},
       "welded vertices on the crossed edges (normals from the field's gradient), triangles from the table"});
  plan.surface_geometry =
      {"surface_geometry", ShaderId::SurfaceGeometry, 1, Domain::MarkedCorners,
       {},
       "geometry shader: marching cubes per cube, triangles with positions and normals (not welded)"};
  // clang-format on
}

// DFSPH (docs/method.md, "DFSPH"; Bender and Koschier 2015, 2017): the WCSPH step's passes from
// the density pass to the integration give way to the factor and the divergence solve, the
// non-pressure forces on its velocities, the step's dt, and the density solve, whose last pass
// integrates. Each solve is a loop of max_iterations recorded iterations (accelerations, Jacobi
// update, check); the check turns the rest into empty indirect dispatches once it has converged.
void add_dfsph(Plan& plan) {
  using D = Domain;
  constexpr std::uint32_t P = FLUID_GROUP_PARTICLES;
  const std::uint32_t n_iter = plan.scene.fluid.max_iterations;
  std::vector<PassDesc>& ps = plan.passes;
  ps.erase(std::remove_if(ps.begin(), ps.end(),
                          [](const PassDesc& p) { return p.name == "boundary_pressure" || p.name == "integrate"; }),
           ps.end());
  PassDesc& forces = ps[plan.pass_index("forces")];
  const bool tension = forces.shader == ShaderId::ForcesTension || forces.shader == ShaderId::ForcesTensionInviscid;
  const bool inviscid = forces.shader == ShaderId::ForcesInviscid || forces.shader == ShaderId::ForcesTensionInviscid;
  forces.shader = tension ? (inviscid ? ShaderId::ForcesDfsphTensionInviscid : ShaderId::ForcesDfsphTension)
                          : (inviscid ? ShaderId::ForcesDfsphInviscid : ShaderId::ForcesDfsph);
  forces.method =
      std::string("non-pressure forces on the divergence-free velocities: viscosity eq. (14) with lap W_visc, ") +
      "the boundary's friction mu_b" + (tension ? ", surface tension and adhesion (Akinci et al. 2013)" : "") +
      (inviscid ? "; no viscosity term (mu = 0)" : "") +
      (plan.scene.fluid.xsph > 0.0 ? "; XSPH's smoothing (xsph / dt') sum_j V_j (v_j - v_i) W" : "") +
      "; a = f / rho + g; the density solve's D_i = V sum_j (v_i - v_j) . grad W_ij + v_i . G_i";
  const bool walls = plan.scene.boundary.particles && !plan.boundary.empty();
  const auto solve = [&](const std::string& which, ShaderId boundary, ShaderId accel, ShaderId update, ShaderId check,
                         const std::string& what) {
    const std::size_t begin = ps.size();
    const std::string boundary_what =
        "kappa_b = max((sum_j kappa_j W + g . sum_j rho_j / rho_0 (x_b - x_j) W) / sum_j W, 0) (Adami et al. 2012 "
        "eq. 27 for kappa = p / rho_0" +
        std::string(which == "divergence" ? ", without g" : "") + ")";
    // clang-format off
    if (walls)
      ps.push_back({which + "_boundary", boundary, FLUID_GROUP_CELLS, D::SolveCells, {},
                    "at each boundary sample " + boundary_what});
    ps.push_back({which + "_accel", accel, P, D::SolveParticles, {},
                  "a_i = -V sum_j (kappa_i + kappa_j) grad W_ij - V sum_b (kappa_i + kappa_b) grad W_ib" +
                      std::string(which == "density" ? ", plus the non-pressure a_i" : "")});
    ps.push_back({which + "_update", update, P, D::SolveParticles, {},
                  "Jacobi: kappa_i = max(kappa_i - (s_i - (A kappa)_i) alpha_i / (2 dt^e), 0), " + what +
                  "; the residual per group"});
    ps.push_back({which + "_check", check, P, D::SolveCheck, {},
                  "the mean residual; no more iterations once at most the tolerance (and the least done)"});
    // clang-format on
    plan.loops.push_back({begin, ps.size(), n_iter});
    // The samples' kappa of the last iteration's update, for the solve's end.
    if (walls)
      ps.push_back({which + "_boundary_end",
                    boundary,
                    FLUID_GROUP_CELLS,
                    D::Cells,
                    {},
                    "the solve's last kappas at the boundary samples"});
  };
  std::vector<PassDesc> tail(ps.begin() + static_cast<std::ptrdiff_t>(plan.pass_index("forces")), ps.end());
  ps.erase(ps.begin() + static_cast<std::ptrdiff_t>(plan.pass_index("forces")), ps.end());
  // clang-format off
  ps.push_back({"dfsph_factor", ShaderId::DfsphFactor, P, D::Particles, {},
                "alpha_i = 1 / (|sum V grad W|^2 + sum_j |V grad W_ij|^2); the divergence solve's source "
                "s_i = max(D rho_i / Dt, 0) / rho_0 and warm start"});
  solve("divergence", ShaderId::DfsphDivergenceBoundary, ShaderId::DfsphDivergenceAccel, ShaderId::DfsphDivergenceUpdate, ShaderId::DfsphDivergenceCheck,
        "e = 1, s_i = -D rho_i / Dt / rho_0");
  ps.push_back({"divergence_apply", ShaderId::DfsphDivergenceApply, P, D::Particles, {},
                "v_i += dt a_i of the divergence solve's kappas; their warm start"});
  ps.push_back(tail[0]);  // forces
  ps.push_back(tail[1]);  // timestep
  ps.push_back({"density_init", ShaderId::DfsphDensityInit, P, D::Particles, {},
                "no walk: the source rho_i / rho_0 + dt D_i (D_i of the forces pass; the accelerations carry the "
                "non-pressure a_i, so the residual is rho*'s); warm start"});
  solve("density", ShaderId::DfsphBoundary, ShaderId::DfsphAccel, ShaderId::DfsphDensityUpdate, ShaderId::DfsphDensityCheck, "e = 2, s_i = 1 - rho*_i / rho_0");
  ps.push_back({"dfsph_integrate", ShaderId::DfsphIntegrate, P, D::Particles, {},
                "v_i = v*_i + dt a_i of the density solve's kappas, x_i += dt v_i; their warm start"});
  // clang-format on
  ps.insert(ps.end(), tail.begin() + 2, tail.end());  // wall_collision
  PassDesc& ts = ps[plan.pass_index("timestep")];
  ts.method =
      "dt = time.dt, or min of the CFL on |v| (cfl 0.4 l / (|v| + dt |a|)), the force bound sqrt(eta l / |a|), "
      "viscous, surface-tension bounds";
}

// Every resource of the table that the plan's parts need, in the table's order. The terrain's
// maps are 2D textures of nx x nz texels, texel (i, k) = [i + nx k], read through the one point
// sampler: the shaders fetch the texels (a gather of the four heights, the four normals at their
// centres) and blend them in their own arithmetic, as terrain.cpp does (a linear filter would
// blend with fixed-point weights, 8 fractional bits in D3D11 and on most GPUs, far from the
// double-precision reference).
void add_resources(Plan& plan, bool tension) {
  for (const ResourceSpec& r : resource_table()) {
    bool needed = r.part == ResourcePart::Step || (r.part == ResourcePart::Terrain && !plan.terrain.empty()) ||
                  (r.part == ResourcePart::Tension && tension) ||
                  (r.part == ResourcePart::Surface && plan.has_surface());
    if (r.part == ResourcePart::Dfsph && plan.has_dfsph()) needed = true;
    if (r.part == ResourcePart::Anisotropic && plan.has_surface() && plan.scene.surface.anisotropic) needed = true;
    if (!needed) continue;
    BufferDesc d{r.id, r.name, r.element_size, resource_count(plan, r.count), r.kind};
    d.format = r.format;
    d.indirect = r.id == ResourceId::SurfCounts || r.id == ResourceId::Solve;  // indirect arguments
    if (r.kind == ResourceKind::Texture2D) d.width = plan.terrain.nx, d.height = plan.terrain.nz;
    plan.buffers.push_back(d);
  }
}

}  // namespace

// The elements of a resource in this plan (resources.def's count).
std::uint64_t resource_count(const Plan& plan, ResourceCount c) {
  const std::uint64_t n = plan.n_particles;
  switch (c) {
    case ResourceCount::One: return 1;
    case ResourceCount::Particles: return n;
    case ResourceCount::ParticleRecords: return n * FLUID_NEIGHBOUR_TEXELS;
    case ResourceCount::Cells: return plan.grid.cells();
    case ResourceCount::ScanBlocks: return plan.grid.scan_blocks();
    case ResourceCount::BoundarySamples: return std::max<std::uint64_t>(1, plan.boundary.positions.size());
    case ResourceCount::TerrainTexels: return std::uint64_t{plan.terrain.nx} * plan.terrain.nz;
    case ResourceCount::Bricks: return plan.bricks();
    case ResourceCount::BrickScanBlocks: return plan.brick_scan_blocks();
    case ResourceCount::Corners: return std::uint64_t{plan.bricks()} * FLUID_GROUP_BRICK;
    case ResourceCount::MeshVertices: return plan.params.surface.vertex_capacity;
    case ResourceCount::MeshIndices: return 3ull * plan.params.surface.triangle_capacity;
    case ResourceCount::ParticleGroups: return (n + FLUID_GROUP_PARTICLES - 1) / FLUID_GROUP_PARTICLES;
  }
  throw std::logic_error("resource_count: unknown count");
}

Plan build_plan(const Scene& scene, std::uint32_t n_particles, const PlanOptions& options) {
  return build_plan(scene, n_particles, scene.terrain.present() ? build_height_field(scene) : HeightField{}, options);
}

static_assert(FLUID_NEIGHBOUR_TEXELS * 2 >= FLUID_NEIGHBOUR_ROWS && FLUID_ROW_CANDIDATES == 64,
              "a neighbour row's mask is two uints, two rows an R32G32B32A32_UINT texel");

std::uint32_t initial_vertex_capacity(std::uint32_t n) { return 4096u + 4u * n; }
std::uint32_t initial_triangle_capacity(std::uint32_t n) { return 8192u + 8u * n; }

Plan build_plan(const Scene& scene, std::uint32_t n_particles, HeightField terrain, const PlanOptions& options) {
  if (n_particles == 0) throw SceneError("scene has no particles: 'blocks' must hold at least one particle");
  Plan plan;
  plan.scene = scene;
  plan.grid = make_grid(scene);
  plan.n_particles = n_particles;
  plan.params = make_params(scene, plan.grid, n_particles);
  plan.terrain = std::move(terrain);
  if (!plan.terrain.empty()) {
    const double top = *std::max_element(plan.terrain.height.begin(), plan.terrain.height.end());
    if (!(top < scene.domain.max.y))  // also catches NaN heights
      throw SceneError("terrain: the height map rises to " + std::to_string(top) + " m, at or above domain.max.y = " +
                       std::to_string(scene.domain.max.y) + " m; raise the domain or lower the terrain");
  }
  check_above_terrain(scene, plan.terrain);
  set_terrain_params(plan.params, plan.terrain);
  const bool has_terrain = !plan.terrain.empty();
  plan.boundary = make_boundary_samples(scene, plan.terrain, plan.grid);
  plan.params.n_boundary = static_cast<std::uint32_t>(plan.boundary.positions.size());
  const bool paper = scene.fluid.pressure_force == PressureForce::Paper;

  using B = ResourceId;

  constexpr std::uint32_t P = FLUID_GROUP_PARTICLES, C = FLUID_GROUP_CELLS, S = FLUID_SCAN_BLOCK;
  using D = Domain;
  const std::vector<RoleBinding> cell_scan = scan_roles(B::CellCount, B::CellStart, B::BlockSums);
  // clang-format off
  plan.passes = {
    // Uniform grid of cell size >= h by counting sort (docs/method.md §1: neighbours within h lie in
    // the 27 surrounding cells).
    {"grid_clear", ShaderId::GridClear, C, D::Cells,
     {},
     "zero the per-cell counts and the step maxima"},
    {"grid_count", ShaderId::GridCount, P, D::Particles,
     {},
     "cell of each particle; atomic count per cell gives its rank within the cell"},
    {"scan_local", ShaderId::ScanLocal, S, D::ScanBlocks,
     {},
     "exclusive prefix sum of the counts within blocks of cells", cell_scan},
    {"scan_blocks", ShaderId::ScanBlocks, S, D::Single,
     {},
     "exclusive prefix sum of the block totals (one group)", cell_scan},
    {"scan_add", ShaderId::ScanAdd, C, D::Cells,
     {},
     "add each block's offset: cell_start = first particle of each cell", cell_scan},
    {"grid_scatter", ShaderId::GridScatter, P, D::Particles,
     {},
     "reorder particles by cell for locality of the neighbour loops"},
    {"grid_order", ShaderId::GridOrder, C, D::Cells,
     {},  // loaded and stored in place
     "each cell's particles by id (insertion sort, a thread per cell): the same order, and the same sums, run after run"},
    // SPH (docs/method.md §1).
    {"density", ShaderId::Density, P, D::ParticleQuads,
     {},
     std::string(paper ? "rho_i = sum_j m W_poly6 + sum_b m W_poly6 (boundary samples); p_i = k (rho_i - rho_0), eq. (12)"
                       : "rho_i = sum_j m W_cubic + sum_b m W_cubic (boundary samples); p_i = k (rho_i - rho_0), eq. (12)") +
         "; the masks of neighbours j != i within h for the passes after it"},
    {"forces", ShaderId::Forces, P, D::Particles,
     {},
     (paper ? std::string("pressure force eq. (11) with grad W_spiky")
            : std::string("pressure force -sum_j m (p_i / rho_i^2 + p_j / rho_j^2) grad W_cubic (conservative)")) +
         ", the boundary samples' at their p_b; viscosity eq. (14) with lap W_visc, the "
         "boundary's friction mu_b; a = f / rho + g"},
    {"timestep", ShaderId::Timestep, FLUID_GROUP_SINGLE, D::Single,
     {},
     "dt = time.dt, or min of the CFL, force and viscous bounds"},
    {"integrate", ShaderId::Integrate, P, D::Particles,
     {},
     "semi-implicit Euler: v += a dt, x += v dt"},
    {"wall_collision", ShaderId::WallCollision, P, D::Particles,
     {},
     "reflection off the domain walls with coefficient c (docs/method.md §2)"},
  };
  // With boundary samples, their pressure between density and forces.
  if (scene.boundary.particles && !plan.boundary.empty()) {
    const auto at = plan.passes.begin() + static_cast<std::ptrdiff_t>(plan.pass_index("forces"));
    plan.passes.insert(
        at, {"boundary_pressure", ShaderId::BoundaryPressure, C, D::Cells,
             {},
             "each boundary sample's pressure from the liquid within h, p_b = (sum_j p_j W + g . sum_j rho_j "
             "(x_b - x_j) W) / sum_j W (Adami et al. 2012, eq. 27); a thread per cell, for its samples"});
  }
  // Surface tension or adhesion (Akinci et al. 2013): the particles' normals after the density,
  // and the forces variant that adds cohesion, curvature and adhesion.
  const bool tension = scene.fluid.surface_tension > 0.0 || scene.boundary.adhesion > 0.0;
  if (tension) {
    const auto at = plan.passes.begin() + static_cast<std::ptrdiff_t>(plan.pass_index("density") + 1);
    plan.passes.insert(at, {"particle_normals", ShaderId::ParticleNormals, P, D::Particles,
                            {},
                            "n_i = h sum_j m / rho_j grad W (Akinci et al. 2013, eq. 6)"});
    PassDesc& f = plan.passes[plan.pass_index("forces")];
    f.shader = ShaderId::ForcesTension;
    f.method += "; surface tension gamma (cohesion C, curvature n_i - n_j, 2 rho_0 / (rho_i + rho_j)) and adhesion "
                "beta (A) to the boundary samples (Akinci et al. 2013)";
  }
  // A liquid without viscosity gets the forces variant without the term.
  if (scene.fluid.viscosity == 0.0) {
    for (PassDesc& p : plan.passes) {
      if (p.shader != ShaderId::Forces && p.shader != ShaderId::ForcesTension) continue;
      p.shader = p.shader == ShaderId::Forces ? ShaderId::ForcesInviscid : ShaderId::ForcesTensionInviscid;
      p.method += "; no viscosity term (mu = 0)";
    }
  }
  if (plan.has_dfsph()) add_dfsph(plan);
  if (has_terrain) {
    plan.passes.push_back(
        {"terrain_collision", ShaderId::TerrainCollision, P, D::Particles,
         {},
         "linear search along A -> B, bisection to the crossing C, reflection with c (docs/method.md §2)"});
  }
  // clang-format on
  if (options.surface.value_or(scene.output.surface)) add_surface(plan);
  add_resources(plan, tension);
  for (PassDesc& p : plan.passes) bind_pass(p, plan.buffers);
  for (PassDesc& p : plan.surface_passes) bind_pass(p, plan.buffers);
  if (plan.has_surface()) bind_pass(plan.surface_geometry, plan.buffers);
  return plan;
}

std::size_t Plan::field_passes() const {
  for (std::size_t k = 0; k < surface_passes.size(); ++k)
    if (surface_passes[k].name == "surface_field") return k + 1;
  throw std::logic_error("Plan::field_passes: the plan has no surface_field pass");
}

void bind_pass(PassDesc& pass, const std::vector<BufferDesc>& buffers) {
  const ShaderInterface shader = shader_interface(pass.shader);
  const auto fail = [&](const std::string& what) {
    throw std::logic_error("pass '" + pass.name + "' (shader '" + shader_stem(pass.shader) + "') " + what);
  };
  if (shader.group_size != 0 && shader.group_size != pass.group_size)
    fail("dispatches groups of " + std::to_string(pass.group_size) + "; its shader's are " +
         std::to_string(shader.group_size));
  pass.bindings.clear();
  for (const ShaderBinding& s : shader.bindings) {
    ResourceId id{};
    const auto role =
        std::find_if(pass.roles.begin(), pass.roles.end(), [&](const RoleBinding& r) { return r.slot == s.slot; });
    if (role != pass.roles.end()) {
      id = role->buffer;
    } else {
      try {
        id = resource_at_slot(s.slot);
      } catch (const std::logic_error&) {
        fail("leaves its shader's role slot " + std::to_string(s.slot) + " without a resource");
      }
    }
    if (std::none_of(buffers.begin(), buffers.end(), [&](const BufferDesc& d) { return d.id == id; }))
      fail(std::string("binds resource '") + resource_spec(id).name + "', which this plan does not hold");
    // (a role's shader declares the format of its view, which is its buffer's own or another)
    pass.bindings.push_back(
        {s.slot, id, s.access, s.reg, s.format == resource_spec(id).format ? TexelFormat::None : s.format});
  }
  assign_registers(pass, buffers);
}

void assign_registers(PassDesc& pass, const std::vector<BufferDesc>& buffers) {
  std::uint32_t uavs = 0, uniforms = 0;
  const auto fail = [&](const std::string& what) {
    throw std::logic_error("pass '" + pass.name + "' " + what + " (Direct3D 11 feature level 11_0)");
  };
  for (Binding& b : pass.bindings) {
    // A typed view: of a typed buffer only, its elements whole texels of the view's format.
    const auto it = std::find_if(buffers.begin(), buffers.end(), [&](const BufferDesc& x) { return x.id == b.buffer; });
    if (it != buffers.end() && (it->kind == ResourceKind::Typed || b.format != TexelFormat::None)) {
      const std::uint32_t t = texel_bytes(view_format(b, *it));
      if (it->kind != ResourceKind::Typed || t == 0 || it->element_size % t != 0)
        throw std::logic_error("pass '" + pass.name + "' views buffer '" + it->name + "' as " +
                               format_name(view_format(b, *it)) + ", which its elements of " +
                               std::to_string(it->element_size) + " bytes are not a whole number of");
    }
    switch (b.access) {
      case Access::Uniform:
        if (uniforms++ > 0) fail("binds more than one parameter block; the shaders read theirs at b0");
        b.reg = 0;
        break;
      case Access::ReadWrite:
        if (uavs == kMaxUavRegisters)
          fail("writes more than " + std::to_string(kMaxUavRegisters) + " buffers; UAV registers are u0-u7");
        b.reg = uavs++;
        break;
      case Access::Read:
        if (b.slot >= kMaxSrvRegisters) fail("reads slot " + std::to_string(b.slot) + "; SRV registers are t0-t127");
        b.reg = b.slot;
        break;
      case Access::Sampled:
        // A texture is an SRV at its slot; a sampler has its own register file, numbered from
        // FLUID_SAMPLER_SLOT_BASE (interop.h).
        if (std::any_of(buffers.begin(), buffers.end(),
                        [&](const BufferDesc& d) { return d.id == b.buffer && d.kind == ResourceKind::Sampler; })) {
          if (b.slot < FLUID_SAMPLER_SLOT_BASE || b.slot - FLUID_SAMPLER_SLOT_BASE >= kMaxSamplerRegisters)
            fail("binds a sampler at slot " + std::to_string(b.slot) + "; sampler registers are s0-s15");
          b.reg = b.slot - FLUID_SAMPLER_SLOT_BASE;
        } else {
          if (b.slot >= kMaxSrvRegisters)
            fail("samples slot " + std::to_string(b.slot) + "; SRV registers are t0-t127");
          b.reg = b.slot;
        }
        break;
    }
  }
}

const BufferDesc& Plan::buffer(ResourceId id) const {
  for (const auto& b : buffers)
    if (b.id == id) return b;
  throw std::logic_error("plan has no such buffer");
}

std::uint64_t Plan::threads(Domain d) const {
  switch (d) {
    case Domain::Particles: return n_particles;
    case Domain::ParticleQuads: return (std::uint64_t{n_particles} + 3) / 4;
    case Domain::Cells: return grid.cells();
    case Domain::ScanBlocks: return static_cast<std::uint64_t>(grid.scan_blocks()) * FLUID_SCAN_BLOCK;
    case Domain::Single: return 1;
    case Domain::Bricks: return bricks();
    case Domain::BrickScanBlocks: return static_cast<std::uint64_t>(brick_scan_blocks()) * FLUID_SCAN_BLOCK;
    case Domain::MarkedBricks:
    case Domain::MarkedCorners: return static_cast<std::uint64_t>(bricks()) * FLUID_GROUP_BRICK;
    case Domain::SolveParticles: return n_particles;
    case Domain::SolveCheck: return FLUID_GROUP_PARTICLES;
    case Domain::SolveCells: return grid.cells();
  }
  return 0;
}

std::uint32_t Plan::groups(const PassDesc& p) const {
  if (p.domain == Domain::Single || p.domain == Domain::SolveCheck) return 1;
  if (p.domain == Domain::MarkedBricks) return bricks();  // at most: a group per marked brick, whatever its size
  return static_cast<std::uint32_t>((threads(p.domain) + p.group_size - 1) / p.group_size);
}

std::vector<std::size_t> Plan::step_sequence() const {
  std::vector<std::size_t> seq;
  std::size_t i = 0;
  for (const PassLoop& loop : loops) {
    for (; i < loop.begin; ++i) seq.push_back(i);
    for (std::uint32_t k = 0; k < loop.count; ++k)
      for (std::size_t j = loop.begin; j < loop.end; ++j) seq.push_back(j);
    i = loop.end;
  }
  for (; i < passes.size(); ++i) seq.push_back(i);
  return seq;
}

std::size_t Plan::pass_index(const std::string& name) const {
  // (the step's passes only)
  for (std::size_t i = 0; i < passes.size(); ++i)
    if (passes[i].name == name) return i;
  throw std::logic_error("plan has no pass named " + name);
}

bool is_per_particle(ResourceId id) {
  const ResourceCount c = resource_spec(id).count;
  return c == ResourceCount::Particles || c == ResourceCount::ParticleRecords;
}

std::uint64_t Plan::particle_bytes() const {
  std::uint64_t total = 0;
  for (const auto& b : buffers)
    if (is_per_particle(b.id)) total += b.bytes();
  return n_particles == 0 ? 0 : total / n_particles;
}

std::uint64_t Plan::device_bytes() const {
  std::uint64_t total = 0;
  for (const auto& b : buffers) total += b.bytes();
  return total;
}

}  // namespace fluid
