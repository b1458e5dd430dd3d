#version 450
#extension GL_GOOGLE_include_directive : require
// Surface, step 2: each particle marks the bricks holding a corner within h of it, and the
// bricks one corner below those (the lowest corner of a cube names the brick that processes the
// cube). The range is widened by one corner on each side against float rounding: marking too
// much costs a little work, marking too little would lose triangles.
#include "common.glsl"
#include "surface.glsl"
layout(local_size_x = FLUID_GROUP_PARTICLES) in;
layout(std430, binding = FLUID_SLOT_PARTICLES) readonly buffer Particles { Particle particles[]; };
layout(std430, binding = FLUID_SLOT_STEP) readonly buffer Step { StepState step; };
layout(std430, binding = FLUID_SLOT_BRICK_FLAGS) writeonly buffer BrickFlags { uvec2 brick_flags[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= step.n_active) return;
  vec3 x = particles[i].position;
  if (any(isnan(x)) || any(isinf(x))) return;
  vec3 lo = floor((x - P.h - S.origin.xyz) / S.origin.w) - 2.0;  // -1 for the cube, -1 for rounding
  vec3 hi = floor((x + P.h - S.origin.xyz) / S.origin.w) + 1.0;
  vec3 top = vec3(S.corner_dims.xyz) - 1.0;
  if (any(lessThan(hi, vec3(0.0))) || any(greaterThan(lo, top))) return;
  uvec3 blo = uvec3(clamp(lo, vec3(0.0), top)) / FLUID_BRICK;
  uvec3 bhi = uvec3(clamp(hi, vec3(0.0), top)) / FLUID_BRICK;
  for (uint bz = blo.z; bz <= bhi.z; ++bz)
    for (uint by = blo.y; by <= bhi.y; ++by)
      for (uint bx = blo.x; bx <= bhi.x; ++bx) brick_flags[brick_linear(uvec3(bx, by, bz))] = uvec2(1u, 0u);
}
