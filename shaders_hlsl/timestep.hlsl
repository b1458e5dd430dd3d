// The step's dt: time.dt, or the smallest of the CFL, force and viscous bounds (docs/method.md §1).
#include "common.hlsli"
RWStructuredBuffer<StepState> step_state : FLUID_UAV(FLUID_SLOT_STEP, 0);

[numthreads(FLUID_GROUP_SINGLE, 1, 1)]
void main() {
  if ((P.flags & FLUID_FLAG_ADAPTIVE_DT) == 0u) {
    step_state[0].dt = P.dt_fixed;
    return;
  }
  float vmax = asfloat(step_state[0].max_speed_bits), amax = asfloat(step_state[0].max_accel_bits);
  float dt = min(P.dt_max, P.cfl * P.h / (P.sound_speed + vmax));
  if (amax > 0.0) dt = min(dt, P.cfl * sqrt(P.h / amax));
  float mu = max(P.viscosity, P.boundary_viscosity);  // the liquid's and the boundary's friction
  if (mu > 0.0) dt = min(dt, P.visc_lambda * P.h2 * P.rest_density / mu);
  step_state[0].dt = dt;
}
