#version 450
#extension GL_GOOGLE_include_directive : require
// Counting sort, step 2b: exclusive prefix sum of the block totals, in place, by one group that
// walks them FLUID_SCAN_BLOCK at a time with a running carry (any number of blocks).
#include "common.glsl"
layout(local_size_x = FLUID_SCAN_BLOCK) in;
layout(std430, binding = FLUID_SLOT_BLOCK_SUMS) buffer BlockSums { uint block_sums[]; };

shared uint tmp[FLUID_SCAN_BLOCK];

void main() {
  uint lid = gl_LocalInvocationID.x;
  uint carry = 0u;
  for (uint base = 0u; base < P.n_scan_blocks; base += FLUID_SCAN_BLOCK) {
    uint b = base + lid;
    uint v = b < P.n_scan_blocks ? block_sums[b] : 0u;
    tmp[lid] = v;
    barrier();
    for (uint off = 1u; off < FLUID_SCAN_BLOCK; off <<= 1u) {
      uint add = lid >= off ? tmp[lid - off] : 0u;
      barrier();
      tmp[lid] += add;
      barrier();
    }
    if (b < P.n_scan_blocks) block_sums[b] = carry + tmp[lid] - v;
    carry += tmp[FLUID_SCAN_BLOCK - 1u];
    barrier();  // everyone has read tmp before the next chunk overwrites it
  }
}
