// Density and pressure by eq. (12) (docs/method.md §1):
//   rho_i = sum_j m W(x_i - x_j, h) + sum_b m W(x_i - x_b, h),  p_i = k (rho_i - rho_0),
//   W = W_poly6 with FLUID_FLAG_PAPER_PRESSURE, else W_cubic (the conservative pressure force's;
//   scene.h), the second sum over the boundary samples with FLUID_FLAG_BOUNDARY (boundary.h)
// (negative p clamped to 0 with FLUID_FLAG_CLAMP_PRESSURE, the default; see scene.h).
// Also each particle's neighbour masks for the passes after it (interop.h, FLUID_SLOT_NEIGHBOURS).
//
// A thread takes four particles, sorted[4t .. 4t + 3] (Domain::ParticleQuads): in cell order
// they are mostly in one cell or in two side by side along x, and then one walk over the rows of
// them all serves the four, each candidate's position loaded once; each particle takes the
// candidates of its own three cells of the row. Those in the next row of cells (the end of a
// row) walk together after.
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
// Two rows' masks a texel, written once a particle's second row is done (five stores a particle:
// on lavapipe an index stored for each neighbour, a list, costs about half this pass's time).
RWBuffer<uint4> neighbours : FLUID_UAV(FLUID_SLOT_NEIGHBOURS, 2);
RWStructuredBuffer<uint> neighbour_count : FLUID_UAV(FLUID_SLOT_NEIGHBOUR_COUNT, 3);
Buffer<uint> boundary_near : FLUID_SRV(FLUID_SLOT_BOUNDARY_NEAR);

// One particle's sums and its record.
struct Sums {
  float3 x;
  int cx;  // its cell's x
  uint i;
  float sum, sum_b;
  uint listed;
  bool unlisted;
  uint start, count;  // the candidates of its own cells of the row being walked
  uint2 mask, held;   // that row's neighbours; the row before, until its texel is written
};

// Particle i's sums, and its cell.
Sums start_sums(uint i, out int3 cell) {
  Sums s;
  s.x = position_of(sorted, i);
  cell = cell_coord(s.x);
  s.cx = cell.x;
  s.i = i;
  s.sum = 0.0;
  s.sum_b = 0.0;
  s.listed = 0u;
  s.unlisted = false;
  s.start = 0u;
  s.count = 0u;
  s.mask = uint2(0u, 0u);
  s.held = uint2(0u, 0u);
  return s;
}

// The particle's own cells of the row at `row` (the linear index of the row's cell x = 0):
// x - 1 .. x + 1, clipped.
void begin_row(inout Sums s, uint row) {
  uint first = row + uint(max(s.cx - 1, 0)), last = row + uint(min(s.cx + 1, int(P.grid_dims.x) - 1));
  s.start = cell_start[first];
  s.count = cell_start[last] + cell_count[last] - s.start;
  s.unlisted = s.unlisted || s.count > FLUID_ROW_CANDIDATES;
  s.mask = uint2(0u, 0u);
}

// Row r done (0 for a row outside the grid): its mask kept, or written with the one before.
void end_row(inout Sums s, uint r) {
  if ((r & 1u) == 0u && r + 1u < FLUID_NEIGHBOUR_ROWS) {
    s.held = s.mask;
    return;
  }
  uint4 t = (r & 1u) != 0u ? uint4(s.held, s.mask) : uint4(s.mask, 0u, 0u);
  neighbours[neighbour_texel(s.i, r)] = t;
}

// Liquid particle j at xj, if among the particle's own candidates.
void add_liquid(inout Sums s, uint j, float3 xj, float inv_h2, bool poly6) {
  uint k = j - s.start;  // (wraps past count below the start)
  if (k >= s.count) return;
  float3 r = s.x - xj;
  float r2 = dot(r, r), q2 = r2 * inv_h2;
  if (q2 < 1.0) s.sum += density_w(q2, poly6);
  if (r2 < P.h2 && j != s.i) {  // the later passes' test
    ++s.listed;
    if (k < 32u) s.mask.x |= 1u << k;
    else if (k < FLUID_ROW_CANDIDATES) s.mask.y |= 1u << (k - 32u);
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
  neighbour_count[s.i] = s.listed | (s.unlisted ? FLUID_NEIGHBOURS_UNLISTED : 0u);
  pressure[s.i] = pressure_of(rho);
}

// One walk over the rows of the cells c0.x - 1 .. x_last + 1 around c0's row, for those of the
// thread's four particles that join it; walls: whether a boundary sample is within a cell of any.
void walk(inout Sums a, inout Sums b, inout Sums c, inout Sums d, bool ja, bool jb, bool jc, bool jd, int3 c0,
          int x_last, float inv_h2, bool poly6, bool walls) {
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy) {
      uint r = uint(3 * (dz + 1) + (dy + 1));
      uint r0, r1;
      if (neighbour_rows(c0, x_last, dy, dz, r0, r1)) {
        uint row = r0 - uint(max(c0.x - 1, 0));
        if (ja) begin_row(a, row);
        if (jb) begin_row(b, row);
        if (jc) begin_row(c, row);
        if (jd) begin_row(d, row);
        uint start = cell_start[r0], end = cell_start[r1] + cell_count[r1];
        for (uint j = start; j < end; ++j) {
          float3 xj = position_of(sorted, j);
          if (ja) add_liquid(a, j, xj, inv_h2, poly6);
          if (jb) add_liquid(b, j, xj, inv_h2, poly6);
          if (jc) add_liquid(c, j, xj, inv_h2, poly6);
          if (jd) add_liquid(d, j, xj, inv_h2, poly6);
        }
        if (walls) {
          uint bstart = boundary_start[r0], bend = boundary_start[r1] + boundary_count[r1];
          for (uint k = bstart; k < bend; ++k) {
            float3 xb = boundary[k].xyz;
            if (ja) add_sample(a, xb, inv_h2, poly6);
            if (jb) add_sample(b, xb, inv_h2, poly6);
            if (jc) add_sample(c, xb, inv_h2, poly6);
            if (jd) add_sample(d, xb, inv_h2, poly6);
          }
        }
      } else {  // outside the grid: no neighbours
        a.mask = uint2(0u, 0u);
        b.mask = a.mask;
        c.mask = a.mask;
        d.mask = a.mask;
      }
      if (ja) end_row(a, r);
      if (jb) end_row(b, r);
      if (jc) end_row(c, r);
      if (jd) end_row(d, r);
    }
}

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint n = step_state[0].n_active, i0 = kParticlesPerThread * id.x;
  if (i0 >= n) return;
  // The thread's four particles (one past the live ones stands in as the first, not written).
  bool live_b = i0 + 1u < n, live_c = i0 + 2u < n, live_d = i0 + 3u < n;
  int3 ca, cb, cc, cd;
  Sums a = start_sums(i0, ca), b = start_sums(live_b ? i0 + 1u : i0, cb);
  Sums c = start_sums(live_c ? i0 + 2u : i0, cc), d = start_sums(live_d ? i0 + 3u : i0, cd);
  float inv_h2 = P.inv_h * P.inv_h;
  bool poly6 = paper_pressure();
  bool walls = (P.flags & FLUID_FLAG_BOUNDARY) != 0u;
  // Walks until each has had one (next_quad_walk, common.hlsli). Every particle sums its own
  // candidates in the order of its own rows, so the sums do not depend on the grouping.
  bool4 left = bool4(true, live_b, live_c, live_d);
  while (any(left)) {
    int3 c0;
    bool4 join;
    int x_last;
    next_quad_walk(ca, cb, cc, cd, left, c0, join, x_last);
    bool near = walls && (boundary_near[cell_linear(c0)] != 0u ||
                          boundary_near[cell_linear(int3(x_last, c0.y, c0.z))] != 0u);
    walk(a, b, c, d, join.x, join.y, join.z, join.w, c0, x_last, inv_h2, poly6, near);
    left = bool4(left.x && !join.x, left.y && !join.y, left.z && !join.z, left.w && !join.w);
  }
  finish(a, poly6);
  if (live_b) finish(b, poly6);
  if (live_c) finish(c, poly6);
  if (live_d) finish(d, poly6);
}
