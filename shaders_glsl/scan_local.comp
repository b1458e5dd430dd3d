#version 450
#extension GL_GOOGLE_include_directive : require
// Counting sort, step 2a: exclusive prefix sum of the cell counts within each block of
// FLUID_SCAN_BLOCK cells (Hillis-Steele in shared memory); each block's total to block_sums.
#include "common.glsl"
layout(local_size_x = FLUID_SCAN_BLOCK) in;
layout(std430, binding = FLUID_SLOT_CELL_COUNT) readonly buffer CellCount { uint cell_count[]; };
layout(std430, binding = FLUID_SLOT_CELL_START) writeonly buffer CellStart { uint cell_start[]; };
layout(std430, binding = FLUID_SLOT_BLOCK_SUMS) writeonly buffer BlockSums { uint block_sums[]; };

shared uint tmp[FLUID_SCAN_BLOCK];

void main() {
  uint c = gl_GlobalInvocationID.x, lid = gl_LocalInvocationID.x;
  uint v = c < P.grid_dims.w ? cell_count[c] : 0u;
  tmp[lid] = v;
  barrier();
  for (uint off = 1u; off < FLUID_SCAN_BLOCK; off <<= 1u) {
    uint add = lid >= off ? tmp[lid - off] : 0u;
    barrier();
    tmp[lid] += add;
    barrier();
  }
  if (c < P.grid_dims.w) cell_start[c] = tmp[lid] - v;
  if (lid == FLUID_SCAN_BLOCK - 1u) block_sums[gl_WorkGroupID.x] = tmp[lid];
}
