// Semi-implicit (symplectic) Euler: v += a dt, then x += v dt. The result keeps the cell order
// of the sorted array, which gives the next step's grid build good locality.
#include "common.hlsli"
Buffer<float4> sorted : FLUID_SRV(FLUID_SLOT_SORTED);
StructuredBuffer<float4> accel : FLUID_SRV(FLUID_SLOT_ACCEL);
StructuredBuffer<StepState> step_state : FLUID_SRV(FLUID_SLOT_STEP);
RWStructuredBuffer<Particle> particles : FLUID_UAV(FLUID_SLOT_PARTICLES, 0);

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint i = id.x;
  if (i >= step_state[0].n_active) return;
  Particle p = particle_of(sorted, i);
  p.velocity += accel[i].xyz * step_state[0].dt;
  p.position += p.velocity * step_state[0].dt;
  particles[i] = p;
}
