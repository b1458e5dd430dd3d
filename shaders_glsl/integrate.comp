#version 450
#extension GL_GOOGLE_include_directive : require
// Semi-implicit (symplectic) Euler: v += a dt, then x += v dt. The result keeps the cell order
// of the sorted array, which gives the next step's grid build good locality.
#include "common.glsl"
layout(local_size_x = FLUID_GROUP_PARTICLES) in;
layout(std430, binding = FLUID_SLOT_SORTED) readonly buffer Sorted { Particle sorted[]; };
layout(std430, binding = FLUID_SLOT_ACCEL) readonly buffer Accel { vec4 accel[]; };
layout(std430, binding = FLUID_SLOT_STEP) readonly buffer Step { StepState step; };
layout(std430, binding = FLUID_SLOT_PARTICLES) writeonly buffer Particles { Particle particles[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= step.n_active) return;
  Particle p = sorted[i];
  p.velocity += accel[i].xyz * step.dt;
  p.position += p.velocity * step.dt;
  particles[i] = p;
}
