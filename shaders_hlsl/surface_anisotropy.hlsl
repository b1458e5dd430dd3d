// Surface, with surface.anisotropic, after the grid passes: each particle's anisotropic kernel
// (Yu and Turk 2013; docs/method.md §3; anisotropic_kernel() in surface.cpp is its reference,
// step for step): from the weights w_j = 1 - (r_j / h)^3 of the particles within h (itself
// included), their weighted mean and covariance (about the particle, so that float keeps the
// spread's digits), the covariance's eigen-decomposition by Jacobi rotations, the radii' ratios
// clamped to 1 / max_stretch, the blend from round by the other particles' weight, the smoothed
// centre and the kernel's shape. A thread a particle, the 27 cells around it.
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

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint i = id.x;
  if (i >= step_state[0].n_active) return;
  float3 x = position_of(sorted, i);
  float h = P.h;
  float inv_h2 = P.inv_h * P.inv_h;
  // The round kernel at the particle: what a non-finite one keeps (the field pass skips nothing).
  float4 centre = float4(x, 1.0);
  float4 shape0 = float4(inv_h2, inv_h2, inv_h2, 0.0), shape1 = float4(0.0, 0.0, 0.0, 0.0);
  if (!any_non_finite(x)) {
    // Sums of w, w d and w d d^T over d = x_j - x, d / h.
    float w_sum = 0.0;
    float3 m = float3(0.0, 0.0, 0.0);
    Sym3 c;
    c.d = float3(0.0, 0.0, 0.0);
    c.o = float3(0.0, 0.0, 0.0);
    int3 ci = cell_coord(x);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy) {
        uint cfirst, clast;
        if (!neighbour_row(ci, dy, dz, cfirst, clast)) continue;
        uint start = cell_start[cfirst], end = cell_start[clast] + cell_count[clast];
        for (uint j = start; j < end; ++j) {
          float3 d = (position_of(sorted, j) - x) * P.inv_h;
          float q2 = dot(d, d);
          if (q2 >= 1.0) continue;
          float w = 1.0 - q2 * sqrt(q2);
          w_sum += w;
          m += w * d;
          c.d += w * d * d;
          c.o += w * float3(d.x * d.y, d.x * d.z, d.y * d.z);
        }
      }
    // Itself is among them: w_sum >= 1. The covariance about the weighted mean, over h^2.
    m /= w_sum;
    float3 cd = c.d / w_sum - m * m;
    float3 co = c.o / w_sum - float3(m.x * m.y, m.x * m.z, m.y * m.z);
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
    float b = clamp((w_sum - 1.0 - FLUID_ANISO_WEIGHT_LO) / (FLUID_ANISO_WEIGHT_HI - FLUID_ANISO_WEIGHT_LO), 0.0, 1.0);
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
  aniso_centre[i] = centre;
  aniso_shape[2u * i] = shape0;
  aniso_shape[2u * i + 1u] = shape1;
}
