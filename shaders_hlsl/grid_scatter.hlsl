// Counting sort, step 3: write each particle to its slot in cell order.
#include "common.hlsli"
StructuredBuffer<Particle> particles : FLUID_SRV(FLUID_SLOT_PARTICLES);
StructuredBuffer<uint> cell_of : FLUID_SRV(FLUID_SLOT_CELL_OF);
StructuredBuffer<uint> rank : FLUID_SRV(FLUID_SLOT_RANK);
Buffer<uint> cell_start : FLUID_SRV(FLUID_SLOT_CELL_START);
RWBuffer<float4> sorted : FLUID_UAV(FLUID_SLOT_SORTED, 0);  // two texels a particle (common.hlsli)
StructuredBuffer<StepState> step_state : FLUID_SRV(FLUID_SLOT_STEP);

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint i = id.x;
  if (i >= step_state[0].n_active) return;
  uint k = cell_start[cell_of[i]] + rank[i];
  Particle p = particles[i];
  sorted[2u * k] = float4(p.position, asfloat(p.id));
  sorted[2u * k + 1u] = float4(p.velocity, p.pad0);
}
