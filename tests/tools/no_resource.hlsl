// A buffer at a slot that no resource or role of the resource table has.
#include "common.hlsli"
RWStructuredBuffer<uint> stray : register(u60);

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  if (id.x < P.n_particles) stray[id.x] = 1u;
}
