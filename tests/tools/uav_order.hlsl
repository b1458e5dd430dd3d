// Two read-write buffers whose Direct3D 11 registers are not u0, u1 in the order of their slots.
#include "common.hlsli"
RWStructuredBuffer<uint> cell_of : FLUID_UAV(FLUID_SLOT_CELL_OF, 1);
RWStructuredBuffer<uint> rank : FLUID_UAV(FLUID_SLOT_RANK, 0);

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  if (id.x < P.n_particles) {
    cell_of[id.x] = 0u;
    rank[id.x] = 0u;
  }
}
