// Density and pressure by eq. (12) (METHOD.md §1):
//   rho_i = sum_j m W(x_i - x_j, h),  p_i = k (rho_i - rho_0),  W = W_poly6 with
//   FLUID_FLAG_PAPER_PRESSURE, else W_spiky (the conservative pressure force's; scene.h)
// (negative p clamped to 0 with FLUID_FLAG_CLAMP_PRESSURE, the default; see scene.h), plus the
// walls' share of the density with FLUID_FLAG_WALL_PRESSURE (common.hlsli). Compiled
// twice (Shaders.cmake): density, and density_terrain with
// FLUID_TERRAIN_SHARE, whose share of the walls includes the ground (terrain.hlsli).
#include "common.hlsli"
StructuredBuffer<Particle> sorted : FLUID_SRV(FLUID_SLOT_SORTED);
StructuredBuffer<uint> cell_count : FLUID_SRV(FLUID_SLOT_CELL_COUNT);
StructuredBuffer<uint> cell_start : FLUID_SRV(FLUID_SLOT_CELL_START);
RWStructuredBuffer<float> density : FLUID_UAV(FLUID_SLOT_DENSITY, 0);
RWStructuredBuffer<float> pressure : FLUID_UAV(FLUID_SLOT_PRESSURE, 1);
StructuredBuffer<StepState> step_state : FLUID_SRV(FLUID_SLOT_STEP);
#ifdef FLUID_TERRAIN_SHARE
#include "terrain.hlsli"
#endif

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint i = id.x;
  if (i >= step_state[0].n_active) return;
  float3 xi = sorted[i].position;
  int3 ci = cell_coord(xi);
  float inv_h2 = P.inv_h * P.inv_h;
  bool poly6 = paper_pressure();
  float sum = 0.0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        int3 cn = ci + int3(dx, dy, dz);
        if (!cell_inside(cn)) continue;
        uint c = cell_linear(cn);
        uint start = cell_start[c], end = start + cell_count[c];
        for (uint j = start; j < end; ++j) {
          float3 r = xi - sorted[j].position;
          float q2 = dot(r, r) * inv_h2;
          if (q2 < 1.0) {
            float d = poly6 ? 1.0 - q2 : 1.0 - sqrt(q2);  // W = poly6_scaled (1 - q^2)^3 or spiky_w_scaled (1 - q)^3
            sum += d * d * d;
          }
        }
      }
  float rho = P.mass * (poly6 ? P.poly6_scaled : P.spiky_w_scaled) * sum;
  if ((P.flags & FLUID_FLAG_WALL_PRESSURE) != 0u) {
    float3 unused;
    float share = wall_share(xi, unused);
#ifdef FLUID_TERRAIN_SHARE
    share = 1.0 - (1.0 - share) * (1.0 - terrain_share(xi, unused));
#endif
    rho += P.rest_density * share;
  }
  density[i] = rho;
  float excess = rho - P.rest_density;
  if ((P.flags & FLUID_FLAG_CLAMP_PRESSURE) != 0u) excess = max(excess, 0.0);
  pressure[i] = P.stiffness * excess;
}
