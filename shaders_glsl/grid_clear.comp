#version 450
#extension GL_GOOGLE_include_directive : require
// Zero the per-cell counts, and the step maxima that the forces pass accumulates.
#include "common.glsl"
layout(local_size_x = FLUID_GROUP_CELLS) in;
layout(std430, binding = FLUID_SLOT_CELL_COUNT) writeonly buffer CellCount { uint cell_count[]; };
layout(std430, binding = FLUID_SLOT_STEP) buffer Step { StepState step; };

void main() {
  uint c = gl_GlobalInvocationID.x;
  if (c == 0u) {
    step.max_speed_bits = 0u;
    step.max_accel_bits = 0u;
  }
  if (c < P.grid_dims.w) cell_count[c] = 0u;
}
