// A shader that agrees with the resource table: a typed view of the density, the particles read,
// the step written (u0, u1 in slot order).
#include "common.hlsli"
StructuredBuffer<Particle> particles : FLUID_SRV(FLUID_SLOT_PARTICLES);
RWBuffer<float> density : FLUID_UAV(FLUID_SLOT_DENSITY, 0);
RWStructuredBuffer<StepState> step_state : FLUID_UAV(FLUID_SLOT_STEP, 1);

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  if (id.x < P.n_particles) density[id.x] = particles[id.x].position.y;
  if (id.x == 0u) step_state[0].n_active = P.n_particles;
}
