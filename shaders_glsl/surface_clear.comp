#version 450
#extension GL_GOOGLE_include_directive : require
// Surface, step 1: unmark every brick and zero the slots' totals (the prefix sum over the slots
// reads all of them).
#include "common.glsl"
#include "surface.glsl"
layout(local_size_x = FLUID_GROUP_CELLS) in;
layout(std430, binding = FLUID_SLOT_BRICK_FLAGS) writeonly buffer BrickFlags { uvec2 brick_flags[]; };
layout(std430, binding = FLUID_SLOT_TOTALS) writeonly buffer Totals { uvec2 totals[]; };

void main() {
  uint b = gl_GlobalInvocationID.x;
  if (b >= S.brick_dims.w) return;
  brick_flags[b] = uvec2(0u);
  totals[b] = uvec2(0u);
}
