#version 450
#extension GL_GOOGLE_include_directive : require
// Surface prefix sum, step c: add each block's offset.
#include "common.glsl"
#include "surface.glsl"
layout(local_size_x = FLUID_GROUP_CELLS) in;
layout(std430, binding = FLUID_SLOT_SCAN_SUMS) readonly buffer ScanSums { uvec2 scan_sums[]; };
layout(std430, binding = FLUID_SLOT_SCAN_OUT) buffer ScanOut { uvec2 scan_out[]; };

void main() {
  uint c = gl_GlobalInvocationID.x;
  if (c < S.brick_dims.w) scan_out[c] += scan_sums[c / FLUID_SCAN_BLOCK];
}
