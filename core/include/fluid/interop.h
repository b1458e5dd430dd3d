// interop.h - the one header shared by C++, GLSL and HLSL.
//
// It holds everything the host and the shaders must agree on: struct layouts, binding slots,
// thread-group sizes and flag bits. Layout rules that keep all three languages identical:
//   * structs contain only 4-byte scalars and 16-byte vectors (float4/uint4), and every vector
//     starts at a 16-byte offset, so C++, GLSL std140/std430 and HLSL cbuffer/StructuredBuffer
//     packing coincide;
//   * a float3 is always followed by a 4-byte scalar, so it never straddles a 16-byte boundary.
// The static_asserts at the end check the C++ side.
#ifndef FLUID_INTEROP_H
#define FLUID_INTEROP_H

#if defined(__cplusplus)
#include <cstdint>
namespace fluid::gpu {
using uint = std::uint32_t;
struct float3 {
  float x, y, z;
};
struct float4 {
  float x, y, z, w;
};
struct uint4 {
  uint x, y, z, w;
};
#define FLUID_CONST(type, name, value) inline constexpr type name = value
#elif defined(FLUID_GLSL)
#define float3 vec3
#define float4 vec4
#define uint4 uvec4
#define FLUID_CONST(type, name, value) const type name = value
#elif defined(FLUID_HLSL)
#define FLUID_CONST(type, name, value) static const type name = value
#else
#error "interop.h: define FLUID_GLSL or FLUID_HLSL when including from a shader"
#endif

// ---- thread-group sizes ---------------------------------------------------------------------
// Also the local_size/numthreads of each shader, so that a pass description and its shader
// cannot disagree.
#define FLUID_GROUP_PARTICLES 128  // passes with one thread per particle
#define FLUID_GROUP_CELLS 256      // passes with one thread per grid cell
#define FLUID_SCAN_BLOCK 256       // cells per block of the prefix sum (= its group size)
#define FLUID_GROUP_SINGLE 1       // the time-step pass: one thread
// The surface grid is cut into bricks of FLUID_BRICK^3 corners; the surface passes that work on
// the bricks near the liquid run one group per brick, one thread per row of FLUID_BRICK corners
// along x (classification, generation: FLUID_GROUP_BRICK_ROWS threads; the field pass two rows a
// thread; on lavapipe every invocation costs, docs/results.md), or one per corner (the geometry
// route's points).
#define FLUID_BRICK 4
#define FLUID_GROUP_BRICK 64       // FLUID_BRICK^3
#define FLUID_GROUP_BRICK_ROWS 16  // FLUID_BRICK^2
#define FLUID_GROUP_BRICK_PAIRS 8  // FLUID_BRICK^2 / 2: the field pass's threads, two rows each
#define FLUID_NO_SLOT 0xffffffffu  // brick_slot of a brick with no liquid near it
// Sweeps of the three Jacobi rotations that diagonalise a particle's covariance for its
// anisotropic kernel (surface_anisotropy.hlsl, surface.cpp): 5 take a 3 x 3 to float precision.
#define FLUID_JACOBI_SWEEPS 5u
// The anisotropic kernel's blend from round, b = clamp((W - LO) / (HI - LO), 0, 1), over the weight W
// = sum_{j != i} (1 - (r_ij / h)^3) of a particle's neighbours within h: a pair (W < 0.9) or a
// line of particles a spacing apart (W = 1.75 at h = 2 spacings) stays round, as spray does in Yu
// and Turk's N_eps rule; a single layer of them (W = 6.1) and a free surface (W > 10) stretch.
#define FLUID_ANISO_WEIGHT_LO 2.0
#define FLUID_ANISO_WEIGHT_HI 5.0

// ---- binding slots --------------------------------------------------------------------------
// One number per resource: the SPIR-V binding in set 0, and the HLSL register index (b for the
// parameters, t for read-only buffers and for textures, u for read-write buffers; samplers
// below). The slots are the resource table's (fluid/resources.def, which says what each holds),
// as FLUID_SLOT_<NAME> in the generated fluid/slots.h.
#include "fluid/slots.h"
// Samplers. Direct3D 11 has 16 sampler registers (s0-s15), fewer than the slots, so a sampler's
// HLSL register is its slot minus FLUID_SAMPLER_SLOT_BASE; glslang adds the base back
// (--shift-sampler-binding, cmake/FluidShaders.cmake), so that the SPIR-V binding is the slot.
#define FLUID_SAMPLER_SLOT_BASE 29
#define FLUID_SAMPLER_TERRAIN \
  0  // the terrain sampler's HLSL register: s0 = FLUID_SLOT_TERRAIN_SAMPLER - FLUID_SAMPLER_SLOT_BASE

// The density pass records each particle's neighbours (j != i, |x_i - x_j|^2 < h^2) for the
// passes after it, which then visit those instead of the 27 cells' candidates (about 33 at rest
// at h = 2 spacings, against some 216), in the same order. The record is a 64-bit mask for each
// of the particle's nine neighbour rows (row r = 3 (dz + 1) + (dy + 1): the cells x - 1 .. x + 1
// of the particle's cell at (y + dy, z + dz), clipped to the grid; common.hlsli, neighbour_row):
// bit k is the row's candidate cell_start[first cell] + k. Two rows a R32G32B32A32_UINT texel
// (texel t: row 2t in x (bits 0-31) and y (32-63), row 2t + 1 in z and w), five texels a particle;
// a row outside the grid is 0. A row of more than FLUID_ROW_CANDIDATES candidates does not fit:
// the particle's count then carries FLUID_NEIGHBOURS_UNLISTED, and the passes after walk the
// cells for it.
#define FLUID_NEIGHBOUR_ROWS 9u
#define FLUID_NEIGHBOUR_TEXELS 5u
#define FLUID_ROW_CANDIDATES 64u
#define FLUID_NEIGHBOURS_UNLISTED 0x80000000u

// grid_order sorts each cell's particles by id, up to this many in a cell (a cell holds about 8
// at h = 2 spacings; more than this only in a run compressed many times over, which keeps the
// atomic order there).
#define FLUID_MAX_ORDERED 128u

// ---- flag bits of SimParams.flags -----------------------------------------------------------
#define FLUID_FLAG_ADAPTIVE_DT 1u     // dt from the CFL/force/viscous bounds, else dt_fixed
#define FLUID_FLAG_CLAMP_PRESSURE 2u  // p = k max(rho - rho_0, 0), else eq. (12) as it stands
#define FLUID_FLAG_BOUNDARY 4u        // the boundary samples' density and pressure (FLUID_SLOT_BOUNDARY*)
#define FLUID_FLAG_TERRAIN 8u         // a height map is bound (FLUID_SLOT_HEIGHTS / NORMALS / TERRAIN_SAMPLER)
#define FLUID_FLAG_PAPER_PRESSURE \
  16u  // density by poly6 and eq. (11); else the cubic spline and the conservative force (scene.h)
#define FLUID_FLAG_DFSPH 32u  // the divergence-free solver (scene.h, Solver::Dfsph): dt by the CFL on |v| alone

// DFSPH (docs/method.md, "DFSPH"): a particle with fewer neighbours (liquid and boundary samples
// within h) than this has a deficient kernel support, and the divergence solve leaves its error
// out (SPlisHSPlasH's threshold for 3D); kappa sums below this magnitude are taken as zero.
#define FLUID_DFSPH_MIN_NEIGHBOURS 20u
// The step's binding bound (StepState::dt_bound).
#define FLUID_DT_FIXED 0u
#define FLUID_DT_CFL 1u
#define FLUID_DT_FORCE 2u
#define FLUID_DT_VISCOUS 3u
#define FLUID_DT_TENSION 4u
#define FLUID_DT_MAX 5u

// The collision search of docs/method.md §2: at most this many linear-search steps per particle, and
// at most this many bisection halvings (the step and the tolerance they bound are policy.h's).
#define FLUID_TERRAIN_MAX_STEPS 4096u
#define FLUID_TERRAIN_MAX_BISECTIONS 24u

// The surface grid and the extraction's constants (core/include/fluid/surface.h).
struct SurfaceParams {
  float4 origin;           // xyz: corner (0, 0, 0) of the grid; w: the cell size
  uint4 corner_dims;       // xyz: corners per axis (cells + 1); w: all corners
  uint4 brick_dims;        // xyz: bricks per axis; w: all bricks
  float iso;               // the surface is where the field crosses iso (inside: field >= iso)
  float volume;            // Scene::particle_volume: each particle's share of the field is volume * W_poly6
  float min_t;             // a vertex stays this fraction of a cell away from the corners
  uint n_scan_blocks;      // ceil(bricks / FLUID_SCAN_BLOCK)
  uint vertex_capacity;    // vertices the vertex buffer holds
  uint triangle_capacity;  // triangles the index buffer holds
  float centre_smoothing;  // surface.centre_smoothing: lambda of the anisotropic kernels' centres
  float max_stretch;       // surface.max_stretch: k_r, their longest radius over the shortest
};

// Simulation constants, uploaded once per scene. Kernel coefficients are computed on the host
// (in double, then rounded) so that every backend uses the same numbers.
struct SimParams {
  float4 domain_min;   // xyz: lower corner of the box; w: unused
  float4 domain_max;   // xyz: upper corner of the box; w: unused
  float4 gravity;      // xyz: m/s^2; w: unused
  uint4 grid_dims;     // xyz: cells per axis; w: total cells
  float4 grid_origin;  // xyz: the grid's lower corner, a cell below and before the box's (make_grid); w: unused
  float cell_size;     // h (>= h suffices), so that neighbours lie in the 27 surrounding cells
  uint n_particles;
  uint n_scan_blocks;  // ceil(cells / FLUID_SCAN_BLOCK)
  uint flags;          // FLUID_FLAG_*
  float h;             // smoothing radius
  float h2;
  float mass;          // particle mass = rest_density * spacing^3
  float rest_density;  // rho_0
  float stiffness;     // k of eq. (12)
  float viscosity;     // mu of eq. (14)
  float collision_c;   // c in [1, 2] of the reflection
  float cfl;           // lambda of the CFL and force bounds
  // Kernel coefficients in scaled form, so that no power of h beyond h^5 meets a float:
  // W_poly6 = poly6_scaled (1 - |r|^2/h^2)^3, |grad W_spiky| = spiky_scaled (1 - |r|/h)^2,
  // lap W_visc = visc_scaled (1 - |r|/h), W_cubic = cubic_scaled w(q) and
  // grad W_cubic = cubic_grad_scaled w'(q) r / |r| (kernels.h).
  float poly6_scaled;          // 315 / (64 pi h^3)
  float spiky_scaled;          // 45 / (pi h^4)
  float visc_scaled;           // 45 / (pi h^5)
  float sound_speed;           // c_s = sqrt(k)
  float dt_fixed;              // time.dt (when not adaptive)
  float dt_max;                // upper bound of the adaptive step
  float visc_lambda;           // constant of the viscous bound dt <= visc_lambda h^2 rho_0 / mu
  float inv_h;                 // 1 / h
  float cubic_scaled;          // 8 / (pi h^3)
  float terrain_eps;           // how far above the surface a corrected particle is put, m
  float terrain_step;          // longest horizontal distance between linear-search samples, m
  float terrain_tolerance;     // the bisection stops when its interval is shorter, m
  float cubic_grad_scaled;     // 8 / (pi h^4)
  float boundary_viscosity;    // mu_b of the boundary's friction (scene.h, BoundaryParams)
  uint n_boundary;             // boundary samples (FLUID_SLOT_BOUNDARY)
  float artificial_viscosity;  // alpha of Monaghan's artificial viscosity (scene.h, FluidParams)
  // DFSPH (FLUID_FLAG_DFSPH): the solves' tolerances (fractions of rho_0: the mean density error;
  // the mean density change over a step) and their iteration limits.
  float density_error;
  float divergence_error;
  uint min_iterations;
  uint max_iterations;
  float volume;      // m / rho_0, each particle's and boundary sample's volume V
  float dt_tension;  // DFSPH with gamma > 0: the surface-tension bound on dt (policy.h), s
  float spacing;     // the particle spacing l (the DFSPH CFL's length)
  float xsph;        // DFSPH's XSPH coefficient (fluid.xsph; 0: none, and with WCSPH)
  // Surface tension and adhesion (Akinci et al. 2013; kernels.h, cohesion / adhesion): x gamma,
  // y beta, z 32 / (pi h^3) (C = z c(q)), w 0.007 / h^3 (A = w a(q)).
  float4 tension;
  float4 terrain_box;     // the height map's extents: min x, min z, max x, max z
  float4 terrain_texel;   // texel size x, z, and their inverses
  uint4 terrain_dims;     // texels nx, nz; zw unused
  SurfaceParams surface;  // the surface passes' (zero in a plan without them)
};

// Per-step scalars, written on the device.
struct StepState {
  uint max_speed_bits;  // max |v| over particles, as float bits (non-negative floats order as uints)
  uint max_accel_bits;  // max |a|, likewise
  float dt;             // the step's dt, written by the time-step pass
  uint n_active;        // particles [0, n_active) are live; the rest of the capacity waits for emitters
  // DFSPH: the iterations each solve took this step and its last error estimate (the mean
  // divergence error over the step, the mean density error, fractions of rho_0).
  uint iterations_divergence;
  uint iterations_density;
  float error_divergence;
  float error_density;
  uint dt_bound;  // FLUID_DT_*: the bound that set dt
  uint pad0;
  uint pad1;
  uint pad2;
};

// A DFSPH solve's loop on the device: the indirect dispatch arguments of its next iteration's
// passes (x = 0 once it has converged: the rest of the recorded iterations dispatch nothing) and
// the iterations it has run.
struct SolveState {
  uint4 dispatch;  // xyz: groups of FLUID_GROUP_PARTICLES (x: 0 when converged); w unused
  uint4 check;     // xyz: the check's one group (x: 0 when converged); w unused
  uint4 cells;     // xyz: groups of FLUID_GROUP_CELLS over the grid's cells (x: 0 when converged); w unused
  uint iteration;  // iterations run so far
  float error;     // the error estimate after the last of them (StepState::error_*)
  uint pad1;
  uint pad2;
};

struct Particle {
  float3 position;
  uint id;  // stable identity across the per-step reordering
  float3 velocity;
  float pad0;
};

// Lorensen and Cline's triangle table (core/src/reference/mc_tables.h): for each of the 256 cases, up
// to 5 triangles as edge numbers, -1 terminated, 16 entries a case.
struct McTables {
  int tri_table[256 * 16];
};

// Written on the device: the arguments of the indirect dispatches (one group per marked brick)
// and of the geometry-shader draw (one point per corner of the marked bricks), the totals, and
// the arguments of a host's indexed draw of the mesh (Backend::DeviceBuffers::draw_args).
struct SurfaceCounts {
  uint4 dispatch;    // xyz: groups (n_active_bricks, 1, 1); w: n_active_bricks
  uint4 draw;        // vertexCount, instanceCount, firstVertex, firstInstance
  uint n_vertices;   // vertices of the mesh (may exceed the capacity: then grow and rerun)
  uint n_triangles;  // triangles of the mesh
  uint pad0;
  uint pad1;
  // At byte 48, VkDrawIndexedIndirectCommand and D3D11's DrawIndexedInstancedIndirect arguments
  // alike: indexCount (3 n_triangles), instanceCount 1, firstIndex 0, vertexOffset 0, then
  // firstInstance 0 in indexed_tail.x. The first four are also DrawInstancedIndirect's
  // (vertexCount = indexCount) for a draw that reads the indices itself by SV_VertexID.
  uint4 draw_indexed;
  uint4 indexed_tail;
};

// One mesh vertex: position (w: its grid edge, 3 * lower corner + axis, as uint bits) and the
// unit normal out of the liquid (w unused; zero where the field has no gradient).
struct SurfaceVertex {
  float4 position;
  float4 normal;
};

#if defined(__cplusplus)
static_assert(sizeof(SimParams) == 368);
static_assert(sizeof(SurfaceParams) == 80);
static_assert(sizeof(McTables) == 4096 * 4);
static_assert(sizeof(SurfaceCounts) == 80);
static_assert(sizeof(SurfaceVertex) == 32);
static_assert(sizeof(StepState) == 48);
static_assert(sizeof(SolveState) == 64);
static_assert(sizeof(Particle) == 32);
static_assert(FLUID_SLOT_TERRAIN_SAMPLER == FLUID_SAMPLER_SLOT_BASE + FLUID_SAMPLER_TERRAIN);
}  // namespace fluid::gpu
#endif

#endif  // FLUID_INTEROP_H
