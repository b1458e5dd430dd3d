// Density and pressure by eq. (12) (METHOD.md §1):
//   rho_i = sum_j m W(x_i - x_j, h) + sum_b m W(x_i - x_b, h),  p_i = k (rho_i - rho_0),
//   W = W_poly6 with FLUID_FLAG_PAPER_PRESSURE, else W_cubic (the conservative pressure force's;
//   scene.h), the second sum over the boundary samples with FLUID_FLAG_BOUNDARY (boundary.h)
// (negative p clamped to 0 with FLUID_FLAG_CLAMP_PRESSURE, the default; see scene.h).
// Also each particle's neighbour list for the passes after it (interop.h, FLUID_MAX_NEIGHBOURS).
//
// A thread takes four particles, sorted[4t .. 4t + 3] (Domain::ParticleQuads): in cell order
// they are mostly in one cell or in two side by side along x, and then one walk over the rows of
// them all serves the four, each candidate's position loaded once. A candidate in a cell beyond a
// particle's own three of the row is farther than a cell (>= h) and adds nothing. A particle in
// another row (the end of a row of cells) walks its own rows after.
#include "common.hlsli"
static const uint kParticlesPerThread = 4u;
Buffer<float4> sorted : FLUID_SRV(FLUID_SLOT_SORTED);
StructuredBuffer<uint> cell_count : FLUID_SRV(FLUID_SLOT_CELL_COUNT);
Buffer<uint> cell_start : FLUID_SRV(FLUID_SLOT_CELL_START);
RWBuffer<float> density : FLUID_UAV(FLUID_SLOT_DENSITY, 0);
RWStructuredBuffer<float> pressure : FLUID_UAV(FLUID_SLOT_PRESSURE, 1);
StructuredBuffer<StepState> step_state : FLUID_SRV(FLUID_SLOT_STEP);
Buffer<float4> boundary : FLUID_SRV(FLUID_SLOT_BOUNDARY);
Buffer<uint> boundary_start : FLUID_SRV(FLUID_SLOT_BOUNDARY_START);
Buffer<uint> boundary_count : FLUID_SRV(FLUID_SLOT_BOUNDARY_COUNT);
// The list, written one index at a time through an R32_UINT view (plan.cpp), read four at a time
// by the passes after (common.hlsli, neighbour_texel). (Texels of four written here would hold four
// lists' partial texels in registers: on lavapipe that made this pass half as slow again.)
RWBuffer<uint> neighbours : FLUID_UAV(FLUID_SLOT_NEIGHBOURS, 2);
RWStructuredBuffer<uint> neighbour_count : FLUID_UAV(FLUID_SLOT_NEIGHBOUR_COUNT, 3);
Buffer<uint> boundary_near : FLUID_SRV(FLUID_SLOT_BOUNDARY_NEAR);

// One particle's sums and its list.
struct Sums {
  float3 x;
  uint i;
  float sum, sum_b;
  uint listed;
};

Sums start_sums(uint i) {
  Sums s;
  s.x = position_of(sorted, i);
  s.i = i;
  s.sum = 0.0;
  s.sum_b = 0.0;
  s.listed = 0u;
  return s;
}

// Liquid particle j at xj.
void add_liquid(inout Sums s, uint j, float3 xj, float inv_h2, bool poly6) {
  float3 r = s.x - xj;
  float r2 = dot(r, r), q2 = r2 * inv_h2;
  if (q2 < 1.0) s.sum += density_w(q2, poly6);
  if (r2 < P.h2 && j != s.i) {  // the later passes' test
    if (s.listed < FLUID_MAX_NEIGHBOURS) neighbours[s.i * FLUID_MAX_NEIGHBOURS + s.listed] = j;
    ++s.listed;
  }
}

void add_sample(inout Sums s, float3 xb, float inv_h2, bool poly6) {
  float3 r = s.x - xb;
  float q2 = dot(r, r) * inv_h2;
  if (q2 < 1.0) s.sum_b += density_w(q2, poly6);
}

void finish(Sums s, bool poly6) {
  float rho = P.mass * (poly6 ? P.poly6_scaled : P.cubic_scaled) * s.sum;
  rho += P.mass * (poly6 ? P.poly6_scaled : P.cubic_scaled) * s.sum_b;
  density[s.i] = rho;
  neighbour_count[s.i] = s.listed;

  pressure[s.i] = pressure_of(rho);
}

// Whether particle k (in cell ck) walks with the thread's first particle (in cell c0): in the same
// row of cells, at most two cells after it. The walk then spans c0.x - 1 .. ck.x + 1.
bool walks_with(int3 c0, int3 ck, bool live) {
  return live && ck.y == c0.y && ck.z == c0.z && ck.x >= c0.x && ck.x <= c0.x + 2;
}

// Particle s's rows alone (one that does not walk with the first).
void walk_alone(inout Sums s, float inv_h2, bool poly6, bool walls) {
  int3 cs = cell_coord(s.x);
  walls = walls && boundary_near[cell_linear(cs)] != 0u;  // no sample within a cell: nothing to add
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy) {
      uint c0, c1;
      if (!neighbour_row(cs, dy, dz, c0, c1)) continue;
      uint start = cell_start[c0], end = cell_start[c1] + cell_count[c1];
      for (uint j = start; j < end; ++j) add_liquid(s, j, position_of(sorted, j), inv_h2, poly6);
      if (!walls) continue;
      uint bstart = boundary_start[c0], bend = boundary_start[c1] + boundary_count[c1];
      for (uint k = bstart; k < bend; ++k) add_sample(s, boundary[k].xyz, inv_h2, poly6);
    }
}

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint n = step_state[0].n_active, i0 = kParticlesPerThread * id.x;
  if (i0 >= n) return;
  // The thread's four particles (one past the live ones stands in as the first, not written).
  bool4 live = bool4(true, i0 + 1u < n, i0 + 2u < n, i0 + 3u < n);
  Sums a = start_sums(i0), b = start_sums(live.y ? i0 + 1u : i0);
  Sums c = start_sums(live.z ? i0 + 2u : i0), d = start_sums(live.w ? i0 + 3u : i0);
  int3 ca = cell_coord(a.x), cb = cell_coord(b.x), cc = cell_coord(c.x), cd = cell_coord(d.x);
  bool with_b = walks_with(ca, cb, live.y), with_c = walks_with(ca, cc, live.z), with_d = walks_with(ca, cd, live.w);
  int x_last = ca.x;
  if (with_b) x_last = max(x_last, cb.x);
  if (with_c) x_last = max(x_last, cc.x);
  if (with_d) x_last = max(x_last, cd.x);
  float inv_h2 = P.inv_h * P.inv_h;
  bool poly6 = paper_pressure();
  bool walls = (P.flags & FLUID_FLAG_BOUNDARY) != 0u;
  bool walls_shared = walls && (boundary_near[cell_linear(ca)] != 0u ||
                                boundary_near[cell_linear(int3(x_last, ca.y, ca.z))] != 0u);
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy) {
      uint c0, c1;
      if (!neighbour_rows(ca, x_last, dy, dz, c0, c1)) continue;
      uint start = cell_start[c0], end = cell_start[c1] + cell_count[c1];
      for (uint j = start; j < end; ++j) {
        float3 xj = position_of(sorted, j);
        add_liquid(a, j, xj, inv_h2, poly6);
        if (with_b) add_liquid(b, j, xj, inv_h2, poly6);
        if (with_c) add_liquid(c, j, xj, inv_h2, poly6);
        if (with_d) add_liquid(d, j, xj, inv_h2, poly6);
      }
      if (!walls_shared) continue;
      uint bstart = boundary_start[c0], bend = boundary_start[c1] + boundary_count[c1];
      for (uint k = bstart; k < bend; ++k) {
        float3 xb = boundary[k].xyz;
        add_sample(a, xb, inv_h2, poly6);
        if (with_b) add_sample(b, xb, inv_h2, poly6);
        if (with_c) add_sample(c, xb, inv_h2, poly6);
        if (with_d) add_sample(d, xb, inv_h2, poly6);
      }
    }
  if (live.y && !with_b) walk_alone(b, inv_h2, poly6, walls);
  if (live.z && !with_c) walk_alone(c, inv_h2, poly6, walls);
  if (live.w && !with_d) walk_alone(d, inv_h2, poly6, walls);
  finish(a, poly6);
  if (live.y) finish(b, poly6);
  if (live.z) finish(c, poly6);
  if (live.w) finish(d, poly6);
}
