#version 450
#extension GL_GOOGLE_include_directive : require
// Surface, step 5: the volume fraction phi = sum_j (m / rho_0) W_poly6(x - x_j, h) at each
// corner of a marked brick (one group per brick), gathered from the 27 grid cells around the
// corner (the grid passes ran on the current positions). surface_field() in surface.cpp is its
// reference.
#include "common.glsl"
#include "surface.glsl"
layout(local_size_x = FLUID_GROUP_BRICK) in;
layout(std430, binding = FLUID_SLOT_SORTED) readonly buffer Sorted { Particle sorted[]; };
layout(std430, binding = FLUID_SLOT_CELL_COUNT) readonly buffer CellCount { uint cell_count[]; };
layout(std430, binding = FLUID_SLOT_CELL_START) readonly buffer CellStart { uint cell_start[]; };
layout(std430, binding = FLUID_SLOT_ACTIVE) readonly buffer Active { uint marked_bricks[]; };
layout(std430, binding = FLUID_SLOT_FIELD) writeonly buffer Field { float field[]; };

void main() {
  uint slot = gl_WorkGroupID.x, l = gl_LocalInvocationID.x;
  uvec3 c = brick_coord(marked_bricks[slot]) * FLUID_BRICK + local_coord(l);
  float phi = 0.0;
  if (corner_inside(ivec3(c))) {
    vec3 x = corner_position(c);
    ivec3 ci = cell_coord(x);
    float inv_h2 = P.inv_h * P.inv_h;
    float sum = 0.0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          ivec3 cn = ci + ivec3(dx, dy, dz);
          if (!cell_inside(cn)) continue;
          uint cc = cell_linear(cn);
          uint start = cell_start[cc], end = start + cell_count[cc];
          for (uint j = start; j < end; ++j) {
            vec3 r = x - sorted[j].position;
            float q2 = dot(r, r) * inv_h2;
            if (q2 < 1.0) {
              float d = 1.0 - q2;
              sum += d * d * d;
            }
          }
        }
    phi = S.volume * P.poly6_scaled * sum;
  }
  field[slot * FLUID_GROUP_BRICK + l] = phi;
}
