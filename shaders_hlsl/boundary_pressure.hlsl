// The boundary samples' pressure (core/include/fluid/boundary.h), interpolated from the liquid
// within h of each (Adami et al. 2012, eq. 27, for a wall at rest):
//   p_b = (sum_j p_j W_bj + g . sum_j rho_j (x_b - x_j) W_bj) / sum_j W_bj,
// W the density kernel (common.hlsli, density_w), clamped to >= 0 with FLUID_FLAG_CLAMP_PRESSURE;
// 0 where no liquid is within h. The forces pass pushes with it (forces.hlsl).
// One thread per grid cell, for the samples of that cell (they are sorted by cell): a cell with
// no sample, or with no particle in the 27 cells around it, costs a few loads, so that the walls
// far from the liquid cost next to nothing.
// Compiled also for the DFSPH solves (shaders.def; docs/method.md, "DFSPH"): with
// FLUID_DFSPH_DENSITY the density solve's kappa at each sample, kappa being the pressure per
// rho_0, kappa_b = max((sum_j kappa_j W_bj + g . sum_j (rho_j / rho_0) (x_b - x_j) W_bj) / sum_j W_bj, 0);
// with FLUID_DFSPH_DIVERGENCE the divergence solve's, without the gravity term (its kappa is per
// second, of a velocity's divergence). The pressure acceleration pushes a particle from a sample
// with the pair's kappa_i + kappa_b (dfsph_accel.hlsl).
#if defined(FLUID_DFSPH_DENSITY) || defined(FLUID_DFSPH_DIVERGENCE)
#define FLUID_BOUNDARY_KAPPA 1
#endif
#include "common.hlsli"
Buffer<float4> sorted : FLUID_SRV(FLUID_SLOT_SORTED);
StructuredBuffer<uint> cell_count : FLUID_SRV(FLUID_SLOT_CELL_COUNT);
Buffer<uint> cell_start : FLUID_SRV(FLUID_SLOT_CELL_START);
#if !defined(FLUID_DFSPH_DIVERGENCE)
Buffer<float> density : FLUID_SRV(FLUID_SLOT_DENSITY);
#endif
Buffer<float4> boundary : FLUID_SRV(FLUID_SLOT_BOUNDARY);
Buffer<uint> boundary_start : FLUID_SRV(FLUID_SLOT_BOUNDARY_START);
Buffer<uint> boundary_count : FLUID_SRV(FLUID_SLOT_BOUNDARY_COUNT);
#if defined(FLUID_BOUNDARY_KAPPA)
Buffer<float> dfsph_kappa : FLUID_SRV(FLUID_SLOT_DFSPH_KAPPA);
RWStructuredBuffer<float> dfsph_boundary_kappa : FLUID_UAV(FLUID_SLOT_DFSPH_BOUNDARY_KAPPA, 0);
#define FLUID_BOUNDARY_OUT dfsph_boundary_kappa
#else
RWStructuredBuffer<float> boundary_pressure : FLUID_UAV(FLUID_SLOT_BOUNDARY_PRESSURE, 0);
#define FLUID_BOUNDARY_OUT boundary_pressure
#endif

[numthreads(FLUID_GROUP_CELLS, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint c = id.x;
  if (c >= P.grid_dims.w) return;
  uint first = boundary_start[c], last = first + boundary_count[c];
  if (first == last) return;
  int3 ci = int3(c % P.grid_dims.x, (c / P.grid_dims.x) % P.grid_dims.y, c / (P.grid_dims.x * P.grid_dims.y));
  uint near = 0u;  // particles in the 27 cells around
  for (int ez = -1; ez <= 1; ++ez)
    for (int ey = -1; ey <= 1; ++ey) {
      uint c0, c1;
      if (neighbour_row(ci, ey, ez, c0, c1)) near += cell_start[c1] + cell_count[c1] - cell_start[c0];
    }
  float inv_h2 = P.inv_h * P.inv_h;
  bool poly6 = paper_pressure();
  // Four samples at a time: one walk over the cell's rows serves them, each candidate's position
  // and density loaded once (its pressure computed from the density, as the forces pass does).
  for (uint b0 = first; b0 < last; b0 += 4u) {
    float3 x0 = boundary[b0].xyz, x1 = boundary[min(b0 + 1u, last - 1u)].xyz;
    float3 x2 = boundary[min(b0 + 2u, last - 1u)].xyz, x3 = boundary[min(b0 + 3u, last - 1u)].xyz;
    float4 bx = float4(x0.x, x1.x, x2.x, x3.x), by = float4(x0.y, x1.y, x2.y, x3.y);
    float4 bz = float4(x0.z, x1.z, x2.z, x3.z);
    float4 sw = float4(0.0, 0.0, 0.0, 0.0), sp = sw, sg = sw;
    if (near > 0u) {
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy) {
          uint c0, c1;
          if (!neighbour_row(ci, dy, dz, c0, c1)) continue;
          uint start = cell_start[c0], end = cell_start[c1] + cell_count[c1];
          for (uint j = start; j < end; ++j) {
            float3 xj = position_of(sorted, j);
            float4 rx = bx - xj.x, ry = by - xj.y, rz = bz - xj.z;
            float4 q2 = (rx * rx + ry * ry + rz * rz) * inv_h2;
            bool4 near_j = q2 < 1.0;
            if (!any(near_j)) continue;
            float4 w = float4(density_w(q2.x, poly6), density_w(q2.y, poly6), density_w(q2.z, poly6),
                              density_w(q2.w, poly6));
#if defined(FLUID_BOUNDARY_KAPPA)
            float p_j = dfsph_kappa[j];
#else
            float rho_j = density[j], p_j = pressure_of(rho_j);  // the density pass's p_j, bit for bit
#endif
            float4 zero = float4(0.0, 0.0, 0.0, 0.0);
            sw += near_j ? w : zero;
            sp += near_j ? p_j * w : zero;
#if !defined(FLUID_DFSPH_DIVERGENCE)
#if defined(FLUID_BOUNDARY_KAPPA)
            float rho_j = density[j] / P.rest_density;  // per rho_0, as kappa is
#endif
            float4 g_r = P.gravity.x * rx + P.gravity.y * ry + P.gravity.z * rz;  // g . r
            sg += near_j ? rho_j * g_r * w : zero;
#endif
          }
        }
    }
    float4 p = sw > 0.0 ? (sp + sg) / sw : float4(0.0, 0.0, 0.0, 0.0);
#if defined(FLUID_BOUNDARY_KAPPA)
    p = max(p, 0.0);  // a solve's kappa is never negative
#else
    if ((P.flags & FLUID_FLAG_CLAMP_PRESSURE) != 0u) p = max(p, 0.0);
#endif
    FLUID_BOUNDARY_OUT[b0] = p.x;
    if (b0 + 1u < last) FLUID_BOUNDARY_OUT[b0 + 1u] = p.y;
    if (b0 + 2u < last) FLUID_BOUNDARY_OUT[b0 + 2u] = p.z;
    if (b0 + 3u < last) FLUID_BOUNDARY_OUT[b0 + 3u] = p.w;
  }
}
