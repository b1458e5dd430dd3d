#version 450
#extension GL_GOOGLE_include_directive : require
// The step's dt: time.dt, or the smallest of the CFL, force and viscous bounds (METHOD.md §1).
#include "common.glsl"
layout(local_size_x = FLUID_GROUP_SINGLE) in;
layout(std430, binding = FLUID_SLOT_STEP) buffer Step { StepState step; };

void main() {
  if ((P.flags & FLUID_FLAG_ADAPTIVE_DT) == 0u) {
    step.dt = P.dt_fixed;
    return;
  }
  float vmax = uintBitsToFloat(step.max_speed_bits), amax = uintBitsToFloat(step.max_accel_bits);
  float dt = min(P.dt_max, P.cfl * P.h / (P.sound_speed + vmax));
  if (amax > 0.0) dt = min(dt, P.cfl * sqrt(P.h / amax));
  if (P.viscosity > 0.0) dt = min(dt, P.visc_lambda * P.h2 * P.rest_density / P.viscosity);
  step.dt = dt;
}
