// common.hlsli - included by every shader of this tree: the interop header, the parameter block
// and the grid helpers; kernels follow docs/method.md §1 in the scaled form documented in interop.h.
//
// Register convention (Shader Model 5, no Vulkan-only attributes): the parameter block is b0; a
// buffer a shader only reads is an SRV t<slot>, with the slots of the resource table
// (fluid/resources.def, as FLUID_SLOT_* in fluid/slots.h); a buffer it writes a UAV. Under
// Direct3D 11 (FLUID_D3D11) a shader's UAVs are u0, u1, ... in the order of their slots
// (FLUID_UAV(slot, reg)): feature level 11_0 has 8 UAV registers, while the slots reach 37.
// Elsewhere (glslang's --hlsl-iomap for Vulkan, which maps register N of any class to SPIR-V
// binding N of set 0) a UAV is u<slot>, its Vulkan binding. The build reads both compiles of
// every shader into the passes' bindings (tools/shader_bindings) and stops where a register or a
// declaration disagrees with the resource table; the Direct3D 11 backend also reflects its DXBC
// against its pass (D3DReflect).
#ifndef FLUID_COMMON_HLSLI
#define FLUID_COMMON_HLSLI

#define FLUID_HLSL
#include "fluid/interop.h"

// register(t<slot>) / register(u<slot>) from an interop.h slot macro (two levels, so that the
// macro expands before the paste).
#define FLUID_PASTE_(a, b) a##b
#define FLUID_PASTE(a, b) FLUID_PASTE_(a, b)
#define FLUID_SRV(slot) register(FLUID_PASTE(t, slot))  // Access::Read
#if defined(FLUID_D3D11)
#define FLUID_UAV(slot, reg) register(FLUID_PASTE(u, reg))  // Access::ReadWrite: the pass's reg-th UAV
#else
#define FLUID_UAV(slot, reg) register(FLUID_PASTE(u, slot))
#endif

cbuffer ParamsBlock : register(FLUID_PASTE(b, FLUID_SLOT_PARAMS)) { SimParams P; };

// The interop macros as unsigned constants, so that index arithmetic stays in uint.
static const uint kBrick = FLUID_BRICK;
static const uint kGroupBrick = FLUID_GROUP_BRICK;
static const uint kScanBlock = FLUID_SCAN_BLOCK;
static const uint kGroupParticles = FLUID_GROUP_PARTICLES;

// Plain Shader Model 5 for every compiler (fxc, vkd3d-shader, glslang): no isnan/isinf (not in
// vkd3d-shader 2.1, and a compiler that assumes finite floats may fold them), no store into a
// vector component chosen at run time (vkd3d-shader 2.1: E5017). Bit tests and selects instead.
bool non_finite(float x) { return (asuint(x) & 0x7fffffffu) >= 0x7f800000u; }  // NaN or +-inf
bool any_non_finite(float3 x) { return any((asuint(x) & 0x7fffffffu) >= 0x7f800000u); }
// v with component a (0, 1, 2) replaced by x.
float3 with_component(float3 v, uint a, float x) {
  return float3(a == 0u ? x : v.x, a == 1u ? x : v.y, a == 2u ? x : v.z);
}
uint3 with_component(uint3 v, uint a, uint x) {
  return uint3(a == 0u ? x : v.x, a == 1u ? x : v.y, a == 2u ? x : v.z);
}
// The unit step along axis a.
uint3 axis_step(uint a) { return with_component(uint3(0u, 0u, 0u), a, 1u); }

// Integer cell coordinates of a position, clamped into the grid.
int3 cell_coord(float3 x) {
  int3 c = int3(floor((x - P.grid_origin.xyz) / P.cell_size));
  return clamp(c, int3(0, 0, 0), int3(P.grid_dims.xyz) - 1);
}

uint cell_linear(int3 c) {
  return uint(c.x) + P.grid_dims.x * (uint(c.y) + P.grid_dims.y * uint(c.z));
}

bool cell_inside(int3 c) {
  return all(c >= int3(0, 0, 0)) && all(c < int3(P.grid_dims.xyz));
}

// The neighbour cells of cell ci as nine rows: the row at (ci.y + dy, ci.z + dz) of the cells
// ci.x - 1 .. ci.x + 1, clipped to the grid, from cell `first` to cell `last`. Cells are numbered
// x-fastest, so the particles (and the boundary samples) of a row lie contiguously, from the
// first cell's start to the last cell's end, in the order the 27-cell loop would visit them.
// False when the row lies outside the grid.
// neighbour_rows: the same for the cells ci.x - 1 .. x_last + 1 of the row (x_last >= ci.x), the
// rows of two particles in the cells ci and (x_last, ci.y, ci.z) at once.
bool neighbour_rows(int3 ci, int x_last, int dy, int dz, out uint first, out uint last) {
  int3 lo = int3(max(ci.x - 1, 0), ci.y + dy, ci.z + dz);
  int3 hi = int3(min(x_last + 1, int(P.grid_dims.x) - 1), lo.y, lo.z);
  first = 0u;
  last = 0u;
  if (!cell_inside(lo)) return false;
  first = cell_linear(lo);
  last = cell_linear(hi);
  return true;
}
bool neighbour_row(int3 ci, int dy, int dz, out uint first, out uint last) {
  return neighbour_rows(ci, ci.x, dy, dz, first, last);
}

// The particles in cell order (ResourceId::Sorted) are a typed buffer (plan.h, ResourceKind::Typed),
// read as Buffer<float4>: particle j is the texels 2j, (position, id bits), and 2j + 1, (velocity,
// pad), each one vector fetch. (On lavapipe a texel fetch loads the SIMD lanes at once, where a
// structured load loads each lane's each float alone: about 6x the cost of a float4.)
float3 position_of(Buffer<float4> sorted, uint j) { return sorted[2u * j].xyz; }
float3 velocity_of(Buffer<float4> sorted, uint j) { return sorted[2u * j + 1u].xyz; }
Particle particle_of(Buffer<float4> sorted, uint j) {
  float4 a = sorted[2u * j], b = sorted[2u * j + 1u];
  Particle p;
  p.position = a.xyz;
  p.id = asuint(a.w);
  p.velocity = b.xyz;
  p.pad0 = b.w;
  return p;
}

// Particle i's neighbour record (ResourceId::Neighbours, typed; interop.h): a 64-bit mask for each
// of its nine neighbour rows, two rows a R32G32B32A32_UINT texel: row r is (x, y) of texel
// neighbour_texel(i, r) if r is even, else (z, w); bit k of the row at (dy, dz) =
// (r % 3 - 1, r / 3 - 1) is the candidate cell_start[first] + k, first the row's first cell
// (neighbour_row). The passes after the density pass visit the bits row after row, lowest first,
// in the order of the cells' candidates (NeighbourWalk).
static const uint kNeighbourTexels = FLUID_NEIGHBOUR_TEXELS;
uint neighbour_texel(uint i, uint r) { return i * kNeighbourTexels + r / 2u; }
bool neighbours_listed(uint count) { return (count & FLUID_NEIGHBOURS_UNLISTED) == 0u; }

// A walk over particle i's recorded neighbours, one a call of next_neighbour, as many calls as its
// count: one loop of `count` pairs in the pass (a CPU device's SIMD lanes then take as long as the
// longest record, not as the longest of each row).
struct NeighbourWalk {
  uint i, r, first;
  int3 ci;
  uint2 mask;  // the bits of row r - 1 not yet visited
};
NeighbourWalk start_neighbours(uint i, int3 ci) {
  NeighbourWalk w;
  w.i = i;
  w.r = 0u;
  w.first = 0u;
  w.ci = ci;
  w.mask = uint2(0u, 0u);
  return w;
}
// The next neighbour's index (false past the last set bit: a record that does not hold `count`).
bool next_neighbour(Buffer<uint4> neighbours, Buffer<uint> cell_start, inout NeighbourWalk w, out uint j) {
  j = 0u;
  while ((w.mask.x | w.mask.y) == 0u) {
    if (w.r >= FLUID_NEIGHBOUR_ROWS) return false;
    uint4 t = neighbours[neighbour_texel(w.i, w.r)];
    w.mask = (w.r & 1u) != 0u ? t.zw : t.xy;
    uint c0, c1;  // the row's first cell: bit 0's candidate (a row with a bit set lies in the grid)
    neighbour_row(w.ci, int(w.r % 3u) - 1, int(w.r / 3u) - 1, c0, c1);
    w.first = cell_start[c0];
    ++w.r;
  }
  if (w.mask.x != 0u) {
    j = w.first + firstbitlow(w.mask.x);
    w.mask.x &= w.mask.x - 1u;
  } else {
    j = w.first + 32u + firstbitlow(w.mask.y);
    w.mask.y &= w.mask.y - 1u;
  }
  return true;
}

// The passes that take four particles a thread (Domain::ParticleQuads: the density pass, the
// surface's anisotropy pass) walk their rows together. The next walk: led by the first particle
// left, joined by those left in its row of cells within two cells after it (`left` and `join`
// over the four, in order; their cells ca .. cd); the walk spans the cells c0.x - 1 .. x_last + 1.
// Mostly one walk serves the four; two where they straddle the end of a row of cells (one walk
// there, not one for each particle past the end, since the SIMD lanes of a CPU device walk as
// long as their longest).
bool walks_with(int3 c0, int3 ck) { return ck.y == c0.y && ck.z == c0.z && ck.x >= c0.x && ck.x <= c0.x + 2; }
void next_quad_walk(int3 ca, int3 cb, int3 cc, int3 cd, bool4 left, out int3 c0, out bool4 join, out int x_last) {
  c0 = left.x ? ca : (left.y ? cb : (left.z ? cc : cd));
  join = bool4(left.x && walks_with(c0, ca), left.y && walks_with(c0, cb), left.z && walks_with(c0, cc),
               left.w && walks_with(c0, cd));
  x_last = c0.x;
  if (join.x) x_last = max(x_last, ca.x);
  if (join.y) x_last = max(x_last, cb.x);
  if (join.z) x_last = max(x_last, cc.x);
  if (join.w) x_last = max(x_last, cd.x);
}

// The paper's pressure form (FLUID_FLAG_PAPER_PRESSURE): poly6 density and eq. 11 with grad
// W_spiky; else the cubic spline for both (scene.h, PressureForce; kernels.h, DensityKernel).
bool paper_pressure() { return (P.flags & FLUID_FLAG_PAPER_PRESSURE) != 0u; }

// Eq. (12)'s pressure of a density (negative p clamped to 0 with FLUID_FLAG_CLAMP_PRESSURE): the
// density pass stores it, and the forces pass computes a neighbour's from its density rather
// than load it (one load less per neighbour), the same float operations, so the same bits.
float pressure_of(float rho) {
  float excess = rho - P.rest_density;
  if ((P.flags & FLUID_FLAG_CLAMP_PRESSURE) != 0u) excess = max(excess, 0.0);
  return P.stiffness * excess;
}

// The density kernel over h^3 (poly6_scaled / cubic_scaled carry the rest), from q^2 = |r|^2 / h^2 < 1.
float density_w(float q2, bool poly6) {
  if (poly6) {
    float d = 1.0 - q2;
    return d * d * d;
  }
  float q = sqrt(q2);
  if (q <= 0.5) return 6.0 * q2 * (q - 1.0) + 1.0;  // 6 q^3 - 6 q^2 + 1
  float d = 1.0 - q;
  return 2.0 * d * d * d;
}

// |grad W| of the pressure force at 0 < q = |r| / h < 1, so that grad W = -pressure_grad r / |r|:
// spiky_scaled (1 - q)^2 with eq. (11), else -cubic_grad_scaled w'(q) (kernels.h, cubic_grad).
float pressure_grad(float q, bool paper) {
  float d = 1.0 - q;
  if (paper) return P.spiky_scaled * d * d;
  return P.cubic_grad_scaled * (q <= 0.5 ? 6.0 * q * (2.0 - 3.0 * q) : 6.0 * d * d);
}

#endif  // FLUID_COMMON_HLSLI
