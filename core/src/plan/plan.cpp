// plan.cpp - assembles the buffers and the pass list of one SPH time step for a scene.
#include "fluid/plan.h"

#include "fluid/policy.h"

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

const char* shader_stem(ShaderId id) {
  switch (id) {
#define FLUID_SHADER(id, stem, file, defines) \
  case ShaderId::id:                          \
    return #stem;
#include "fluid/shaders.def"
#undef FLUID_SHADER
  }
  throw std::logic_error("shader_stem: unknown shader id");
}

const char* format_name(TexelFormat f) {
  switch (f) {
    case TexelFormat::None: return "none";
    case TexelFormat::R32Float: return "R32_FLOAT";
    case TexelFormat::R32G32B32A32Float: return "R32G32B32A32_FLOAT";
    case TexelFormat::R32Uint: return "R32_UINT";
    case TexelFormat::R32G32B32A32Uint: return "R32G32B32A32_UINT";
  }
  throw std::logic_error("format_name: unknown texel format");
}

std::uint32_t texel_bytes(TexelFormat f) {
  switch (f) {
    case TexelFormat::None: return 0;
    case TexelFormat::R32Float: return 4;
    case TexelFormat::R32G32B32A32Float: return 16;
    case TexelFormat::R32Uint: return 4;
    case TexelFormat::R32G32B32A32Uint: return 16;
  }
  throw std::logic_error("texel_bytes: unknown texel format");
}

const char* resource_kind_name(ResourceKind k) {
  switch (k) {
    case ResourceKind::Storage: return "buffer";
    case ResourceKind::Uniform: return "uniform";
    case ResourceKind::Texture2D: return "texture 2D";
    case ResourceKind::Sampler: return "sampler";
    case ResourceKind::Typed: return "typed buffer";
  }
  throw std::logic_error("resource_kind_name: unknown resource kind");
}

std::uint64_t BufferDesc::texels(TexelFormat f) const {
  const std::uint32_t t = texel_bytes(f == TexelFormat::None ? format : f);
  return t == 0 ? 0 : bytes() / t;
}

TexelFormat view_format(const Binding& b, const BufferDesc& d) {
  return b.format == TexelFormat::None ? d.format : b.format;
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

Binding u(BufferId b) { return {0, b, Access::Uniform}; }
Binding r(std::uint32_t slot, BufferId b) { return {slot, b, Access::Read}; }
Binding w(std::uint32_t slot, BufferId b) { return {slot, b, Access::ReadWrite}; }

// A buffer the neighbour loops read through typed views (ResourceKind::Typed): `count`
// elements of `size` bytes, each size / texel_bytes(f) texels of format f.
BufferDesc typed(BufferId id, const char* name, std::uint32_t size, std::uint64_t count, TexelFormat f) {
  return {id, name, size, count, ResourceKind::Typed, false, 0, 0, f};
}

// The terrain's maps as 2D textures of nx x nz texels, texel (i, k) = [i + nx k], and the one
// point sampler they are read through. The shaders fetch the texels (a gather of the four
// heights, the four normals at their centres) and blend them in their own arithmetic, as
// terrain.cpp does: a linear filter would blend with fixed-point weights (8 fractional bits in
// D3D11 and on most GPUs), far from the double-precision reference.
void add_terrain_maps(Plan& plan) {
  const std::uint32_t nx = plan.terrain.nx, nz = plan.terrain.nz;
  const auto texture = [&](BufferId id, const char* name, TexelFormat f) {
    return BufferDesc{id, name, texel_bytes(f), std::uint64_t{nx} * nz, ResourceKind::Texture2D, false, nx, nz, f};
  };
  plan.buffers.push_back(texture(BufferId::Heights, "heights", TexelFormat::R32Float));
  plan.buffers.push_back(texture(BufferId::Normals, "normals", TexelFormat::R32G32B32A32Float));
  plan.buffers.push_back({BufferId::TerrainSampler, "terrain_sampler", 0, 1, ResourceKind::Sampler});
}

// What a pass that reads the terrain's maps binds.
std::vector<Binding> terrain_maps() {
  return {{FLUID_SLOT_HEIGHTS, BufferId::Heights, Access::Sampled},
          {FLUID_SLOT_NORMALS, BufferId::Normals, Access::Sampled},
          {FLUID_SLOT_TERRAIN_SAMPLER, BufferId::TerrainSampler, Access::Sampled}};
}

// The surface extraction (METHOD.md §3) as passes over bricks of FLUID_BRICK^3 corners of the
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
  const std::uint64_t bricks = plan.bricks(), corners = bricks * FLUID_GROUP_BRICK;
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

  using B = BufferId;
  const auto uint2 = static_cast<std::uint32_t>(2 * sizeof(std::uint32_t));
  plan.buffers.push_back({B::McTables, "mc_tables", sizeof(gpu::McTables), 1});
  plan.buffers.push_back({B::BrickFlags, "brick_flags", uint2, bricks});
  plan.buffers.push_back({B::SlotScan, "slot_scan", uint2, bricks});
  plan.buffers.push_back({B::ScanSums, "scan_sums", uint2, plan.brick_scan_blocks()});
  // The two the marching passes look every corner's value up through: typed (texel fetches).
  plan.buffers.push_back(typed(B::BrickSlot, "brick_slot", 4, bricks, TexelFormat::R32Uint));
  plan.buffers.push_back({B::Active, "active", 4, bricks});
  plan.buffers.push_back({B::SurfCounts, "surf_counts", sizeof(gpu::SurfaceCounts), 1, ResourceKind::Storage, true});
  plan.buffers.push_back(typed(B::Field, "field", 4, corners, TexelFormat::R32Float));
  plan.buffers.push_back(typed(B::Items, "items", uint2, corners, TexelFormat::R32Uint));  // two texels an item
  plan.buffers.push_back(typed(B::Cases, "cases", 4, corners, TexelFormat::R32Uint));
  plan.buffers.push_back({B::Totals, "totals", uint2, bricks});
  plan.buffers.push_back({B::Bases, "bases", uint2, bricks});
  plan.buffers.push_back({B::Vertices, "vertices", sizeof(gpu::SurfaceVertex), sp.vertex_capacity});
  plan.buffers.push_back({B::Indices, "indices", 4, 3ull * sp.triangle_capacity});

  // The grid passes again, on the positions as they are now (the step's grid is from before its
  // integration), so that the field pass can gather its neighbours.
  for (const PassDesc& p : plan.passes) {
    plan.surface_passes.push_back(p);
    plan.surface_passes.back().name = "surface_" + p.name;
    if (p.name == "grid_order") break;
  }
  const auto scan = [&](const std::string& name, BufferId in, BufferId out, const std::string& what) {
    constexpr std::uint32_t S = FLUID_SCAN_BLOCK;
    plan.surface_passes.push_back(
        {name + "_local",
         ShaderId::SurfaceScanLocal,
         S,
         Domain::BrickScanBlocks,
         {u(B::Params), r(FLUID_SLOT_SCAN_IN, in), w(FLUID_SLOT_SCAN_OUT, out), w(FLUID_SLOT_SCAN_SUMS, B::ScanSums)},
         "exclusive prefix sum of the " + what + " within blocks of bricks"});
    plan.surface_passes.push_back({name + "_blocks",
                                   ShaderId::SurfaceScanBlocks,
                                   S,
                                   Domain::Single,
                                   {u(B::Params), w(FLUID_SLOT_SCAN_SUMS, B::ScanSums)},
                                   "exclusive prefix sum of the block totals (one group)"});
    plan.surface_passes.push_back({name + "_add",
                                   ShaderId::SurfaceScanAdd,
                                   FLUID_GROUP_CELLS,
                                   Domain::Bricks,
                                   {u(B::Params), r(FLUID_SLOT_SCAN_SUMS, B::ScanSums), w(FLUID_SLOT_SCAN_OUT, out)},
                                   "add each block's offset"});
  };
  // The marked bricks' passes: a group a brick, a thread a row of its FLUID_BRICK corners along x
  // (the field pass: two rows).
  constexpr std::uint32_t R = FLUID_GROUP_BRICK_ROWS;
  static_assert(R == FLUID_BRICK * FLUID_BRICK && FLUID_GROUP_BRICK == R * FLUID_BRICK &&
                2 * FLUID_GROUP_BRICK_PAIRS == R);
  // clang-format off
  plan.surface_passes.push_back(
      {"surface_clear", ShaderId::SurfaceClear, FLUID_GROUP_CELLS, Domain::Bricks,
       {u(B::Params), w(FLUID_SLOT_BRICK_FLAGS, B::BrickFlags), w(FLUID_SLOT_TOTALS, B::Totals)},
       "unmark every brick, zero the slots' totals"});
  plan.surface_passes.push_back(
      {"surface_mark", ShaderId::SurfaceMark, FLUID_GROUP_PARTICLES, Domain::Particles,
       {u(B::Params), r(FLUID_SLOT_SORTED, B::Sorted), r(FLUID_SLOT_STEP, B::Step),
        w(FLUID_SLOT_BRICK_FLAGS, B::BrickFlags)},
       "mark the bricks with a corner within h of the particle, or one cell below such a corner"});
  scan("surface_slots", B::BrickFlags, B::SlotScan, "brick marks");
  plan.surface_passes.push_back(
      {"surface_compact", ShaderId::SurfaceCompact, FLUID_GROUP_CELLS, Domain::Bricks,
       {u(B::Params), r(FLUID_SLOT_BRICK_FLAGS, B::BrickFlags), r(FLUID_SLOT_SCAN_OUT, B::SlotScan),
        w(FLUID_SLOT_BRICK_SLOT, B::BrickSlot), w(FLUID_SLOT_ACTIVE, B::Active), w(FLUID_SLOT_SURF_COUNTS, B::SurfCounts)},
       "list the marked bricks by slot; the indirect arguments"});
  plan.surface_passes.push_back(
      {"surface_field", ShaderId::SurfaceField, FLUID_GROUP_BRICK_PAIRS, Domain::MarkedBricks,
       {u(B::Params), r(FLUID_SLOT_SORTED, B::Sorted), r(FLUID_SLOT_CELL_COUNT, B::CellCount),
        r(FLUID_SLOT_CELL_START, B::CellStart), r(FLUID_SLOT_ACTIVE, B::Active), w(FLUID_SLOT_FIELD, B::Field)},
       "phi = sum_j (m / rho_0) W_poly6 at each corner of a marked brick, 27-cell gather"});
  plan.surface_passes.push_back(
      {"surface_classify", ShaderId::SurfaceClassify, R, Domain::MarkedBricks,
       {u(B::Params), r(FLUID_SLOT_MC_TABLES, B::McTables), r(FLUID_SLOT_ACTIVE, B::Active), r(FLUID_SLOT_BRICK_SLOT, B::BrickSlot),
        r(FLUID_SLOT_FIELD, B::Field), w(FLUID_SLOT_ITEMS, B::Items), w(FLUID_SLOT_CASES, B::Cases),
        w(FLUID_SLOT_TOTALS, B::Totals)},
       "per corner: crossed edges (vertices) and its cube's triangles; prefix sum within the brick"});
  scan("surface_bases", B::Totals, B::Bases, "slots' vertex and triangle totals");
  plan.surface_passes.push_back(
      {"surface_generate", ShaderId::SurfaceGenerate, R, Domain::MarkedBricks,
       {u(B::Params), r(FLUID_SLOT_MC_TABLES, B::McTables), r(FLUID_SLOT_ACTIVE, B::Active), r(FLUID_SLOT_BRICK_SLOT, B::BrickSlot),
        r(FLUID_SLOT_FIELD, B::Field), r(FLUID_SLOT_ITEMS, B::Items), r(FLUID_SLOT_CASES, B::Cases), r(FLUID_SLOT_TOTALS, B::Totals),
        r(FLUID_SLOT_BASES, B::Bases), w(FLUID_SLOT_VERTICES, B::Vertices), w(FLUID_SLOT_INDICES, B::Indices),
        w(FLUID_SLOT_SURF_COUNTS, B::SurfCounts)},
       "welded vertices on the crossed edges (normals from the field's gradient), triangles from the table"});
  plan.surface_geometry =
      {"surface_geometry", ShaderId::SurfaceGeometry, 1, Domain::MarkedCorners,
       {u(B::Params), r(FLUID_SLOT_MC_TABLES, B::McTables), r(FLUID_SLOT_ACTIVE, B::Active),
        r(FLUID_SLOT_BRICK_SLOT, B::BrickSlot), r(FLUID_SLOT_FIELD, B::Field)},
       "geometry shader: marching cubes per cube, triangles with positions and normals (not welded)"};
  // clang-format on
}

}  // namespace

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
  set_terrain_params(plan.params, plan.terrain);
  const bool has_terrain = !plan.terrain.empty();
  plan.boundary = make_boundary_samples(scene, plan.terrain, plan.grid);
  plan.params.n_boundary = static_cast<std::uint32_t>(plan.boundary.positions.size());
  const bool paper = scene.fluid.pressure_force == PressureForce::Paper;

  const std::uint64_t n = n_particles, cells = plan.grid.cells(), blocks = plan.grid.scan_blocks();
  using B = BufferId;
  plan.buffers = {
      {B::Params, "params", sizeof(gpu::SimParams), 1, ResourceKind::Uniform},
      {B::Particles, "particles", sizeof(gpu::Particle), n},
      // Read by the neighbour loops as two float4 texels a particle: (position, id), (velocity, pad).
      typed(B::Sorted, "sorted", sizeof(gpu::Particle), n, TexelFormat::R32G32B32A32Float),
      {B::CellOf, "cell_of", 4, n},
      {B::Rank, "rank", 4, n},
      // The rows' bounds every neighbour walk looks up, and the samples': typed too.
      // (cell_count stays a structured buffer: as a typed one, grid_clear's stores to it and to
      // step were lost under Direct3D 11 on Wine, and its atomics in grid_count are few.)
      {B::CellCount, "cell_count", 4, cells},
      typed(B::CellStart, "cell_start", 4, cells, TexelFormat::R32Uint),
      {B::BlockSums, "block_sums", 4, blocks},
      typed(B::Density, "density", 4, n, TexelFormat::R32Float),
      {B::Pressure, "pressure", 4, n},
      {B::Accel, "accel", sizeof(gpu::float4), n},
      {B::Step, "step", sizeof(gpu::StepState), 1},
      // The boundary samples (at least one element: a buffer of no bytes cannot be bound).
      typed(B::Boundary, "boundary", sizeof(gpu::float4), std::max<std::uint64_t>(1, plan.boundary.positions.size()),
            TexelFormat::R32G32B32A32Float),
      typed(B::BoundaryStart, "boundary_start", 4, cells, TexelFormat::R32Uint),
      typed(B::BoundaryCount, "boundary_count", 4, cells, TexelFormat::R32Uint),
      typed(B::BoundaryNear, "boundary_near", 4, cells, TexelFormat::R32Uint),
      {B::BoundaryPressure, "boundary_pressure", 4, std::max<std::uint64_t>(1, plan.boundary.positions.size())},
      // Nine rows' masks of neighbours, two a texel (interop.h; common.hlsli, neighbour_masks).
      typed(B::Neighbours, "neighbours", 16, n * FLUID_NEIGHBOUR_TEXELS, TexelFormat::R32G32B32A32Uint),
      {B::NeighbourCount, "neighbour_count", 4, n},
  };
  if (has_terrain) add_terrain_maps(plan);

  constexpr std::uint32_t P = FLUID_GROUP_PARTICLES, C = FLUID_GROUP_CELLS, S = FLUID_SCAN_BLOCK;
  using D = Domain;
  // clang-format off
  plan.passes = {
    // Uniform grid of cell size >= h by counting sort (METHOD.md §1: neighbours within h lie in
    // the 27 surrounding cells).
    {"grid_clear", ShaderId::GridClear, C, D::Cells,
     {u(B::Params), w(FLUID_SLOT_CELL_COUNT, B::CellCount), w(FLUID_SLOT_STEP, B::Step)},
     "zero the per-cell counts and the step maxima"},
    {"grid_count", ShaderId::GridCount, P, D::Particles,
     {u(B::Params), r(FLUID_SLOT_PARTICLES, B::Particles), w(FLUID_SLOT_CELL_OF, B::CellOf),
      w(FLUID_SLOT_RANK, B::Rank), w(FLUID_SLOT_CELL_COUNT, B::CellCount), r(FLUID_SLOT_STEP, B::Step)},
     "cell of each particle; atomic count per cell gives its rank within the cell"},
    {"scan_local", ShaderId::ScanLocal, S, D::ScanBlocks,
     {u(B::Params), r(FLUID_SLOT_CELL_COUNT, B::CellCount), w(FLUID_SLOT_CELL_START, B::CellStart),
      w(FLUID_SLOT_BLOCK_SUMS, B::BlockSums)},
     "exclusive prefix sum of the counts within blocks of cells"},
    {"scan_blocks", ShaderId::ScanBlocks, S, D::Single,
     {u(B::Params), w(FLUID_SLOT_BLOCK_SUMS, B::BlockSums)},
     "exclusive prefix sum of the block totals (one group)"},
    {"scan_add", ShaderId::ScanAdd, C, D::Cells,
     {u(B::Params), r(FLUID_SLOT_BLOCK_SUMS, B::BlockSums), w(FLUID_SLOT_CELL_START, B::CellStart)},
     "add each block's offset: cell_start = first particle of each cell"},
    {"grid_scatter", ShaderId::GridScatter, P, D::Particles,
     {u(B::Params), r(FLUID_SLOT_PARTICLES, B::Particles), r(FLUID_SLOT_CELL_OF, B::CellOf),
      r(FLUID_SLOT_RANK, B::Rank), r(FLUID_SLOT_CELL_START, B::CellStart), w(FLUID_SLOT_SORTED, B::Sorted),
      r(FLUID_SLOT_STEP, B::Step)},
     "reorder particles by cell for locality of the neighbour loops"},
    {"grid_order", ShaderId::GridOrder, C, D::Cells,
     {u(B::Params), r(FLUID_SLOT_CELL_COUNT, B::CellCount), r(FLUID_SLOT_CELL_START, B::CellStart),
      {FLUID_SLOT_SORTED, B::Sorted, Access::ReadWrite, 0, TexelFormat::R32Float}},  // loaded and stored in place
     "each cell's particles by id (insertion sort, a thread per cell): the same order, and the same sums, run after run"},
    // SPH (METHOD.md §1).
    {"density", ShaderId::Density, P, D::ParticleQuads,
     {u(B::Params), r(FLUID_SLOT_SORTED, B::Sorted), r(FLUID_SLOT_CELL_COUNT, B::CellCount),
      r(FLUID_SLOT_CELL_START, B::CellStart), w(FLUID_SLOT_DENSITY, B::Density), w(FLUID_SLOT_PRESSURE, B::Pressure),
      r(FLUID_SLOT_STEP, B::Step), r(FLUID_SLOT_BOUNDARY, B::Boundary),
      r(FLUID_SLOT_BOUNDARY_START, B::BoundaryStart), r(FLUID_SLOT_BOUNDARY_COUNT, B::BoundaryCount),
      r(FLUID_SLOT_BOUNDARY_NEAR, B::BoundaryNear),
      w(FLUID_SLOT_NEIGHBOURS, B::Neighbours),
      w(FLUID_SLOT_NEIGHBOUR_COUNT, B::NeighbourCount)},
     std::string(paper ? "rho_i = sum_j m W_poly6 + sum_b m W_poly6 (boundary samples); p_i = k (rho_i - rho_0), eq. (12)"
                       : "rho_i = sum_j m W_cubic + sum_b m W_cubic (boundary samples); p_i = k (rho_i - rho_0), eq. (12)") +
         "; the masks of neighbours j != i within h for the passes after it"},
    {"forces", ShaderId::Forces, P, D::Particles,
     {u(B::Params), r(FLUID_SLOT_SORTED, B::Sorted), r(FLUID_SLOT_CELL_COUNT, B::CellCount),
      r(FLUID_SLOT_CELL_START, B::CellStart), r(FLUID_SLOT_DENSITY, B::Density),
      w(FLUID_SLOT_ACCEL, B::Accel), w(FLUID_SLOT_STEP, B::Step), r(FLUID_SLOT_BOUNDARY, B::Boundary),
      r(FLUID_SLOT_BOUNDARY_START, B::BoundaryStart), r(FLUID_SLOT_BOUNDARY_COUNT, B::BoundaryCount),
      r(FLUID_SLOT_BOUNDARY_NEAR, B::BoundaryNear),
      r(FLUID_SLOT_BOUNDARY_PRESSURE, B::BoundaryPressure), r(FLUID_SLOT_NEIGHBOURS, B::Neighbours),
      r(FLUID_SLOT_NEIGHBOUR_COUNT, B::NeighbourCount)},
     (paper ? std::string("pressure force eq. (11) with grad W_spiky")
            : std::string("pressure force -sum_j m (p_i / rho_i^2 + p_j / rho_j^2) grad W_cubic (conservative)")) +
         ", the boundary samples' at their p_b; viscosity eq. (14) with lap W_visc, the "
         "boundary's friction mu_b; a = f / rho + g"},
    {"timestep", ShaderId::Timestep, FLUID_GROUP_SINGLE, D::Single,
     {u(B::Params), w(FLUID_SLOT_STEP, B::Step)},
     "dt = time.dt, or min of the CFL, force and viscous bounds"},
    {"integrate", ShaderId::Integrate, P, D::Particles,
     {u(B::Params), r(FLUID_SLOT_SORTED, B::Sorted), r(FLUID_SLOT_ACCEL, B::Accel), r(FLUID_SLOT_STEP, B::Step),
      w(FLUID_SLOT_PARTICLES, B::Particles)},
     "semi-implicit Euler: v += a dt, x += v dt"},
    {"wall_collision", ShaderId::WallCollision, P, D::Particles,
     {u(B::Params), w(FLUID_SLOT_PARTICLES, B::Particles), r(FLUID_SLOT_STEP, B::Step)},
     "reflection off the domain walls with coefficient c (METHOD.md §2)"},
  };
  // With boundary samples, their pressure between density and forces.
  if (scene.boundary.particles && !plan.boundary.empty()) {
    const auto at = plan.passes.begin() + static_cast<std::ptrdiff_t>(plan.pass_index("forces"));
    plan.passes.insert(
        at, {"boundary_pressure", ShaderId::BoundaryPressure, C, D::Cells,
             {u(B::Params), r(FLUID_SLOT_SORTED, B::Sorted), r(FLUID_SLOT_CELL_COUNT, B::CellCount),
              r(FLUID_SLOT_CELL_START, B::CellStart), r(FLUID_SLOT_DENSITY, B::Density),
              r(FLUID_SLOT_BOUNDARY, B::Boundary),
              r(FLUID_SLOT_BOUNDARY_START, B::BoundaryStart), r(FLUID_SLOT_BOUNDARY_COUNT, B::BoundaryCount),
              w(FLUID_SLOT_BOUNDARY_PRESSURE, B::BoundaryPressure)},
             "each boundary sample's pressure from the liquid within h, p_b = (sum_j p_j W + g . sum_j rho_j "
             "(x_b - x_j) W) / sum_j W (Adami et al. 2012, eq. 27); a thread per cell, for its samples"});
  }
  // Surface tension or adhesion (Akinci et al. 2013): the particles' normals after the density,
  // and the forces variant that adds cohesion, curvature and adhesion.
  const bool tension = scene.fluid.surface_tension > 0.0 || scene.boundary.adhesion > 0.0;
  if (tension) {
    plan.buffers.push_back({B::ParticleNormal, "particle_normal", sizeof(gpu::float4), n});
    const auto at = plan.passes.begin() + static_cast<std::ptrdiff_t>(plan.pass_index("density") + 1);
    plan.passes.insert(at, {"particle_normals", ShaderId::ParticleNormals, P, D::Particles,
                            {u(B::Params), r(FLUID_SLOT_SORTED, B::Sorted), r(FLUID_SLOT_CELL_COUNT, B::CellCount),
                             r(FLUID_SLOT_CELL_START, B::CellStart), r(FLUID_SLOT_DENSITY, B::Density),
                             r(FLUID_SLOT_STEP, B::Step), w(FLUID_SLOT_PARTICLE_NORMAL, B::ParticleNormal),
                             r(FLUID_SLOT_NEIGHBOURS, B::Neighbours), r(FLUID_SLOT_NEIGHBOUR_COUNT, B::NeighbourCount)},
                            "n_i = h sum_j m / rho_j grad W (Akinci et al. 2013, eq. 6)"});
    PassDesc& f = plan.passes[plan.pass_index("forces")];
    f.shader = ShaderId::ForcesTension;
    f.bindings.push_back(r(FLUID_SLOT_PARTICLE_NORMAL, B::ParticleNormal));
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
  if (has_terrain) {
    plan.passes.push_back(
        {"terrain_collision", ShaderId::TerrainCollision, P, D::Particles,
         {u(B::Params), r(FLUID_SLOT_SORTED, B::Sorted), w(FLUID_SLOT_PARTICLES, B::Particles), r(FLUID_SLOT_STEP, B::Step)},
         "linear search along A -> B, bisection to the crossing C, reflection with c (METHOD.md §2)"});
    for (const Binding& b : terrain_maps()) plan.passes.back().bindings.push_back(b);
  }
  // clang-format on
  if (options.surface.value_or(scene.output.surface)) add_surface(plan);
  for (PassDesc& p : plan.passes) assign_registers(p, plan.buffers);
  for (PassDesc& p : plan.surface_passes) assign_registers(p, plan.buffers);
  if (plan.has_surface()) assign_registers(plan.surface_geometry, plan.buffers);
  return plan;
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

const BufferDesc& Plan::buffer(BufferId id) const {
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
  }
  return 0;
}

std::uint32_t Plan::groups(const PassDesc& p) const {
  if (p.domain == Domain::Single) return 1;
  if (p.domain == Domain::MarkedBricks) return bricks();  // at most: a group per marked brick, whatever its size
  return static_cast<std::uint32_t>((threads(p.domain) + p.group_size - 1) / p.group_size);
}

std::size_t Plan::pass_index(const std::string& name) const {
  // (the step's passes only)
  for (std::size_t i = 0; i < passes.size(); ++i)
    if (passes[i].name == name) return i;
  throw std::logic_error("plan has no pass named " + name);
}

bool is_per_particle(BufferId id) {
  switch (id) {
    case BufferId::Particles:
    case BufferId::Sorted:
    case BufferId::CellOf:
    case BufferId::Rank:
    case BufferId::Density:
    case BufferId::Pressure:
    case BufferId::Accel:
    case BufferId::ParticleNormal:
    case BufferId::Neighbours:
    case BufferId::NeighbourCount: return true;
    default: return false;
  }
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
