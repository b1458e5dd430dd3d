#version 450
#extension GL_GOOGLE_include_directive : require
// Reflection off the domain walls with the paper's coefficient c (METHOD.md §2, the wall as the
// surface): x' = x + c ((C - x) . n) n, and v' = v - c (v . n) n when moving into the wall.
#include "common.glsl"
layout(local_size_x = FLUID_GROUP_PARTICLES) in;
layout(std430, binding = FLUID_SLOT_PARTICLES) buffer Particles { Particle particles[]; };
layout(std430, binding = FLUID_SLOT_STEP) readonly buffer Step { StepState step; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= step.n_active) return;
  vec3 x = particles[i].position, v = particles[i].velocity;
  vec3 lo = P.domain_min.xyz, hi = P.domain_max.xyz;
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
