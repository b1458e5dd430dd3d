// Reflection off the domain walls with the paper's coefficient c (docs/method.md §2, the wall as the
// surface): x' = x + c ((C - x) . n) n, and v' = v - c (v . n) n when moving into the wall.
#include "common.hlsli"
RWStructuredBuffer<Particle> particles : FLUID_UAV(FLUID_SLOT_PARTICLES, 0);
StructuredBuffer<StepState> step_state : FLUID_SRV(FLUID_SLOT_STEP);

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint i = id.x;
  if (i >= step_state[0].n_active) return;
  float3 x = particles[i].position, v = particles[i].velocity;
  float3 lo = P.domain_min.xyz, hi = P.domain_max.xyz;
  float c = P.collision_c;
  for (int a = 0; a < 3; ++a) {
    if (x[a] < lo[a]) {
      x[a] += c * (lo[a] - x[a]);
      if (v[a] < 0.0) v[a] -= c * v[a];
    } else if (x[a] > hi[a]) {
      x[a] += c * (hi[a] - x[a]);
      if (v[a] > 0.0) v[a] -= c * v[a];
    }
  }
  // An elastic bounce can overshoot the opposite wall in a box thinner than one step's travel.
  particles[i].position = clamp(x, lo, hi);
  particles[i].velocity = v;
}
