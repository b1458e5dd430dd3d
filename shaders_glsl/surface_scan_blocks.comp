#version 450
#extension GL_GOOGLE_include_directive : require
// Surface prefix sum, step b: exclusive prefix sum of the block totals, in place, by one group
// walking them FLUID_SCAN_BLOCK at a time with a running carry.
#include "common.glsl"
#include "surface.glsl"
layout(local_size_x = FLUID_SCAN_BLOCK) in;
layout(std430, binding = FLUID_SLOT_SCAN_SUMS) buffer ScanSums { uvec2 scan_sums[]; };

shared uvec2 tmp[FLUID_SCAN_BLOCK];

void main() {
  uint lid = gl_LocalInvocationID.x;
  uvec2 carry = uvec2(0u);
  for (uint base = 0u; base < S.n_scan_blocks; base += FLUID_SCAN_BLOCK) {
    uint b = base + lid;
    uvec2 v = b < S.n_scan_blocks ? scan_sums[b] : uvec2(0u);
    tmp[lid] = v;
    barrier();
    for (uint off = 1u; off < FLUID_SCAN_BLOCK; off <<= 1u) {
      uvec2 add = lid >= off ? tmp[lid - off] : uvec2(0u);
      barrier();
      tmp[lid] += add;
      barrier();
    }
    if (b < S.n_scan_blocks) scan_sums[b] = carry + tmp[lid] - v;
    carry += tmp[FLUID_SCAN_BLOCK - 1u];
    barrier();
  }
}
