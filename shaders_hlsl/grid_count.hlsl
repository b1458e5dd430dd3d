// Counting sort, step 1: the cell of each particle, and its rank within the cell from an atomic
// counter (any order within a cell is valid).
#include "common.hlsli"
StructuredBuffer<Particle> particles : FLUID_SRV(FLUID_SLOT_PARTICLES);
RWStructuredBuffer<uint> cell_of : FLUID_UAV(FLUID_SLOT_CELL_OF, 0);
RWStructuredBuffer<uint> rank : FLUID_UAV(FLUID_SLOT_RANK, 1);
RWStructuredBuffer<uint> cell_count : FLUID_UAV(FLUID_SLOT_CELL_COUNT, 2);
StructuredBuffer<StepState> step_state : FLUID_SRV(FLUID_SLOT_STEP);

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint i = id.x;
  if (i >= step_state[0].n_active) return;
  uint c = cell_linear(cell_coord(particles[i].position));
  cell_of[i] = c;
  uint r;
  InterlockedAdd(cell_count[c], 1u, r);
  rank[i] = r;
}
