#version 450
#extension GL_GOOGLE_include_directive : require
// Counting sort, step 2c: add each block's offset, giving the index of each cell's first particle.
#include "common.glsl"
layout(local_size_x = FLUID_GROUP_CELLS) in;
layout(std430, binding = FLUID_SLOT_BLOCK_SUMS) readonly buffer BlockSums { uint block_sums[]; };
layout(std430, binding = FLUID_SLOT_CELL_START) buffer CellStart { uint cell_start[]; };

void main() {
  uint c = gl_GlobalInvocationID.x;
  if (c < P.grid_dims.w) cell_start[c] += block_sums[c / FLUID_SCAN_BLOCK];
}
