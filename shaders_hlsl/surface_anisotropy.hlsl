// Surface, with surface.anisotropic, after the grid passes: each particle's anisotropic kernel
// (Yu and Turk 2013; docs/method.md §3; anisotropic_kernel() in surface.cpp is its reference,
// step for step): from the weights w_j = 1 - (r_j / h)^3 of the particles within h (itself
// included), their weighted mean and covariance (about the particle, so that float keeps the
// spread's digits), the covariance's eigen-decomposition by Jacobi rotations, the radii' ratios
// clamped to 1 / max_stretch, the blend from round by the other particles' weight, the smoothed
// centre and the kernel's shape. Four particles a thread (below), the 27 cells around each.
#include "common.hlsli"
#include "surface.hlsli"
Buffer<float4> sorted : FLUID_SRV(FLUID_SLOT_SORTED);
StructuredBuffer<uint> cell_count : FLUID_SRV(FLUID_SLOT_CELL_COUNT);
Buffer<uint> cell_start : FLUID_SRV(FLUID_SLOT_CELL_START);
StructuredBuffer<StepState> step_state : FLUID_SRV(FLUID_SLOT_STEP);
RWBuffer<float4> aniso_centre : FLUID_UAV(FLUID_SLOT_ANISO_CENTRE, 0);
RWBuffer<float4> aniso_shape : FLUID_UAV(FLUID_SLOT_ANISO_SHAPE, 1);

// A symmetric 3x3 matrix: d = (xx, yy, zz), o = (xy, xz, yz).
struct Sym3 {
  float3 d, o;
};

// One Jacobi rotation of the pair (p, q), r the third index, zeroing a_pq (Numerical Recipes'
// form: a_pp -= t a_pq, a_qq += t a_pq, a_rp = c a_rp - s a_rq, a_rq = s a_rp + c a_rq), and the
// eigenvectors' columns p and q of v with it. The pairs are constants where it is called.
void jacobi_rotate(inout float app, inout float aqq, inout float apq, inout float arp, inout float arq,
                   inout float3 vp, inout float3 vq) {
  if (apq == 0.0) return;
  float theta = clamp((aqq - app) / (2.0 * apq), -1e15, 1e15);
  float t = (theta >= 0.0 ? 1.0 : -1.0) / (abs(theta) + sqrt(theta * theta + 1.0));
  float c = 1.0 / sqrt(t * t + 1.0), s = t * c;
  app -= t * apq;
  aqq += t * apq;
  apq = 0.0;
  float rp = arp, rq = arq;
  arp = c * rp - s * rq;
  arq = s * rp + c * rq;
  float3 p0 = vp, q0 = vq;
  vp = c * p0 - s * q0;
  vq = s * p0 + c * q0;
}

// One particle's sums of w, w d and w d d^T over d = (x_j - x) / h, and its own candidates of the
// row being walked (its cells x - 1 .. x + 1).
struct Sums {
  float3 x;
  int cx;
  uint i;
  uint start, count;
  float w_sum;
  float3 m;
  Sym3 c;
};

Sums start_sums(uint i, out int3 cell) {
  Sums s;
  s.x = position_of(sorted, i);
  cell = cell_coord(s.x);
  s.cx = cell.x;
  s.i = i;
  s.start = 0u;
  s.count = 0u;
  s.w_sum = 0.0;
  s.m = float3(0.0, 0.0, 0.0);
  s.c.d = float3(0.0, 0.0, 0.0);
  s.c.o = float3(0.0, 0.0, 0.0);
  return s;
}

void begin_row(inout Sums s, uint row) {
  uint first = row + uint(max(s.cx - 1, 0)), last = row + uint(min(s.cx + 1, int(P.grid_dims.x) - 1));
  s.start = cell_start[first];
  s.count = cell_start[last] + cell_count[last] - s.start;
}

void add(inout Sums s, uint j, float3 xj) {
  if (j - s.start >= s.count) return;  // (wraps below the start)
  float3 d = (xj - s.x) * P.inv_h;
  float q2 = dot(d, d);
  if (q2 >= 1.0) return;
  float w = 1.0 - q2 * sqrt(q2);
  s.w_sum += w;
  s.m += w * d;
  s.c.d += w * d * d;
  s.c.o += w * float3(d.x * d.y, d.x * d.z, d.y * d.z);
}

// The kernel from the sums; written at the particle's slot.
void finish(Sums s) {
  float3 x = s.x;
  float h = P.h;
  float inv_h2 = P.inv_h * P.inv_h;
  // The round kernel at the particle: what a non-finite one keeps (the field pass skips nothing).
  float4 centre = float4(x, 1.0);
  float4 shape0 = float4(inv_h2, inv_h2, inv_h2, 0.0), shape1 = float4(0.0, 0.0, 0.0, 0.0);
  if (!any_non_finite(x)) {
    // Itself is among them: w_sum >= 1. The covariance about the weighted mean, over h^2.
    float3 m = s.m / s.w_sum;
    float3 cd = s.c.d / s.w_sum - m * m;
    float3 co = s.c.o / s.w_sum - float3(m.x * m.y, m.x * m.z, m.y * m.z);
    float axx = cd.x, ayy = cd.y, azz = cd.z, axy = co.x, axz = co.y, ayz = co.z;
    float3 v0 = float3(1.0, 0.0, 0.0), v1 = float3(0.0, 1.0, 0.0), v2 = float3(0.0, 0.0, 1.0);
    // v holds the eigenvectors as columns: v0 = column 0 etc., so that v[k][p] is vp[k].
    for (uint sweep = 0u; sweep < FLUID_JACOBI_SWEEPS; ++sweep) {
      jacobi_rotate(axx, ayy, axy, axz, ayz, v0, v1);  // (0, 1), r = 2: a_rp = xz, a_rq = yz
      jacobi_rotate(axx, azz, axz, axy, ayz, v0, v2);  // (0, 2), r = 1: a_rp = xy, a_rq = yz
      jacobi_rotate(ayy, azz, ayz, axy, axz, v1, v2);  // (1, 2), r = 0: a_rp = xy, a_rq = xz
    }
    float3 values = float3(axx, ayy, azz);
    float top = max(values.x, max(values.y, values.z));
    float kr = S.max_stretch;
    float3 ratio = float3(1.0, 1.0, 1.0);
    if (top > 1e-12) ratio = sqrt(max(values, top / (kr * kr)) / top);
    float b = clamp((s.w_sum - 1.0 - FLUID_ANISO_WEIGHT_LO) / (FLUID_ANISO_WEIGHT_HI - FLUID_ANISO_WEIGHT_LO), 0.0,
                    1.0);
    float3 shift = S.centre_smoothing * b * (m * h);
    float R = h - length(shift);
    float3 r = R * (1.0 + b * (ratio - 1.0));
    float3 inv = 1.0 / (r * r);
    centre = float4(x + shift, (h / r.x) * (h / r.y) * (h / r.z));
    // shape = sum_k e_k e_k^T / r_k^2, e_k = column k of v.
    float3 e0 = v0 * inv.x, e1 = v1 * inv.y, e2 = v2 * inv.z;
    shape0 = float4(v0.x * e0.x + v1.x * e1.x + v2.x * e2.x, v0.y * e0.y + v1.y * e1.y + v2.y * e2.y,
                    v0.z * e0.z + v1.z * e1.z + v2.z * e2.z, v0.x * e0.y + v1.x * e1.y + v2.x * e2.y);
    shape1 = float4(v0.x * e0.z + v1.x * e1.z + v2.x * e2.z, v0.y * e0.z + v1.y * e1.z + v2.y * e2.z, 0.0, 0.0);
  }
  aniso_centre[s.i] = centre;
  aniso_shape[2u * s.i] = shape0;
  aniso_shape[2u * s.i + 1u] = shape1;
}

// One walk over the rows of the cells c0.x - 1 .. x_last + 1 around c0's row, for those of the
// thread's four particles that join it.
void walk(inout Sums a, inout Sums b, inout Sums c, inout Sums d, bool ja, bool jb, bool jc, bool jd, int3 c0,
          int x_last) {
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy) {
      uint r0, r1;
      if (!neighbour_rows(c0, x_last, dy, dz, r0, r1)) continue;
      uint row = r0 - uint(max(c0.x - 1, 0));
      if (ja) begin_row(a, row);
      if (jb) begin_row(b, row);
      if (jc) begin_row(c, row);
      if (jd) begin_row(d, row);
      uint start = cell_start[r0], end = cell_start[r1] + cell_count[r1];
      for (uint j = start; j < end; ++j) {
        float3 xj = position_of(sorted, j);
        if (ja) add(a, j, xj);
        if (jb) add(b, j, xj);
        if (jc) add(c, j, xj);
        if (jd) add(d, j, xj);
      }
    }
}

// A thread takes four particles, sorted[4t .. 4t + 3] (Domain::ParticleQuads), as the density
// pass does: in cell order they mostly share a row of cells, and one walk over the union of their
// rows serves them all, each candidate's position loaded once. Each sums its own candidates in the
// order of its own rows, so the sums are those of a walk of its own.
[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint n = step_state[0].n_active, i0 = 4u * id.x;
  if (i0 >= n) return;
  bool live_b = i0 + 1u < n, live_c = i0 + 2u < n, live_d = i0 + 3u < n;
  int3 ca, cb, cc, cd;
  Sums a = start_sums(i0, ca), b = start_sums(live_b ? i0 + 1u : i0, cb);
  Sums c = start_sums(live_c ? i0 + 2u : i0, cc), d = start_sums(live_d ? i0 + 3u : i0, cd);
  bool4 left = bool4(true, live_b, live_c, live_d);
  while (any(left)) {  // next_quad_walk: common.hlsli
    int3 c0;
    bool4 join;
    int x_last;
    next_quad_walk(ca, cb, cc, cd, left, c0, join, x_last);
    walk(a, b, c, d, join.x, join.y, join.z, join.w, c0, x_last);
    left = bool4(left.x && !join.x, left.y && !join.y, left.z && !join.z, left.w && !join.w);
  }
  finish(a);
  if (live_b) finish(b);
  if (live_c) finish(c);
  if (live_d) finish(d);
}
