// The density buffer declared structured, where the resource table makes it a typed buffer
// (R32_FLOAT): the bindings table must refuse it, naming the shader and the slot.
#include "common.hlsli"
RWStructuredBuffer<float> density : FLUID_UAV(FLUID_SLOT_DENSITY, 0);

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  if (id.x < P.n_particles) density[id.x] = 0.0;
}
