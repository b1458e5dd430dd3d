#version 450
#extension GL_GOOGLE_include_directive : require
// Surface prefix sum, step a: exclusive prefix sum of uint2 values over the bricks within blocks
// of FLUID_SCAN_BLOCK (Hillis-Steele in shared memory), each block's total to the block sums.
// Bound by role (FLUID_SLOT_SCAN_*): it scans the brick marks, then the slots' totals.
#include "common.glsl"
#include "surface.glsl"
layout(local_size_x = FLUID_SCAN_BLOCK) in;
layout(std430, binding = FLUID_SLOT_SCAN_IN) readonly buffer ScanIn { uvec2 scan_in[]; };
layout(std430, binding = FLUID_SLOT_SCAN_OUT) writeonly buffer ScanOut { uvec2 scan_out[]; };
layout(std430, binding = FLUID_SLOT_SCAN_SUMS) writeonly buffer ScanSums { uvec2 scan_sums[]; };

shared uvec2 tmp[FLUID_SCAN_BLOCK];

void main() {
  uint c = gl_GlobalInvocationID.x, lid = gl_LocalInvocationID.x;
  uvec2 v = c < S.brick_dims.w ? scan_in[c] : uvec2(0u);
  tmp[lid] = v;
  barrier();
  for (uint off = 1u; off < FLUID_SCAN_BLOCK; off <<= 1u) {
    uvec2 add = lid >= off ? tmp[lid - off] : uvec2(0u);
    barrier();
    tmp[lid] += add;
    barrier();
  }
  if (c < S.brick_dims.w) scan_out[c] = tmp[lid] - v;
  if (lid == FLUID_SCAN_BLOCK - 1u) scan_sums[gl_WorkGroupID.x] = tmp[lid];
}
