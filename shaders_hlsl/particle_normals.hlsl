// The surface tension's normals (Akinci, Akinci and Teschner 2013, eq. 6):
//   n_i = h sum_j m / rho_j grad W(x_i - x_j),
// grad W the pressure force's (common.hlsli, pressure_grad): zero inside the liquid, about one
// spacing^-1 h long at its surface. Only in a plan with surface tension or adhesion.
#include "common.hlsli"
Buffer<float4> sorted : FLUID_SRV(FLUID_SLOT_SORTED);
StructuredBuffer<uint> cell_count : FLUID_SRV(FLUID_SLOT_CELL_COUNT);
Buffer<uint> cell_start : FLUID_SRV(FLUID_SLOT_CELL_START);
Buffer<float> density : FLUID_SRV(FLUID_SLOT_DENSITY);
StructuredBuffer<StepState> step_state : FLUID_SRV(FLUID_SLOT_STEP);
RWStructuredBuffer<float4> particle_normal : FLUID_UAV(FLUID_SLOT_PARTICLE_NORMAL, 0);
Buffer<uint4> neighbours : FLUID_SRV(FLUID_SLOT_NEIGHBOURS);  // row masks (common.hlsli)
StructuredBuffer<uint> neighbour_count : FLUID_SRV(FLUID_SLOT_NEIGHBOUR_COUNT);

// Particle j's share of the sum, for j != i within h.
float3 normal_term(float3 xi, uint j, bool paper) {
  float3 r = xi - position_of(sorted, j);
  float r2 = dot(r, r);
  if (r2 >= P.h2 || r2 <= 0.0) return float3(0.0, 0.0, 0.0);
  float len = sqrt(r2);
  // grad W = -pressure_grad r / |r|
  return -(P.mass / density[j] * pressure_grad(len * P.inv_h, paper) / len) * r;
}

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint i = id.x;
  if (i >= step_state[0].n_active) return;
  float3 xi = position_of(sorted, i);
  int3 ci = cell_coord(xi);
  bool paper = paper_pressure();
  float3 sum = float3(0.0, 0.0, 0.0);
  uint count = neighbour_count[i];
  if (neighbours_listed(count)) {  // the density pass's record (common.hlsli)
    NeighbourWalk walk = start_neighbours(i, ci);
    uint j;
    for (uint k = 0u; k < count && next_neighbour(neighbours, cell_start, walk, j); ++k)
      sum += normal_term(xi, j, paper);
  } else {  // a row of more candidates than a mask holds: the cells' candidates, in the same order
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy) {
        uint c0, c1;
        if (!neighbour_row(ci, dy, dz, c0, c1)) continue;
        uint start = cell_start[c0], end = cell_start[c1] + cell_count[c1];
        for (uint j = start; j < end; ++j)
          if (j != i) sum += normal_term(xi, j, paper);
      }
  }
  particle_normal[i] = float4(P.h * sum, 0.0);
}
