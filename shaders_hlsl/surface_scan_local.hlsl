// Surface prefix sum, step a: exclusive prefix sum of uint2 values over the bricks within blocks
// of FLUID_SCAN_BLOCK (group_scan.hlsli), each block's total to the block sums.
// Bound by role (FLUID_SLOT_SCAN_*): it scans the brick marks, then the slots' totals.
#include "common.hlsli"
#include "surface.hlsli"
StructuredBuffer<uint2> scan_in : FLUID_SRV(FLUID_SLOT_SCAN_IN);
RWStructuredBuffer<uint2> scan_out : FLUID_UAV(FLUID_SLOT_SCAN_OUT, 0);
RWStructuredBuffer<uint2> scan_sums : FLUID_UAV(FLUID_SLOT_SCAN_SUMS, 1);

#define FLUID_SCAN_TYPE uint2
#define FLUID_SCAN_SIZE FLUID_SCAN_BLOCK
#include "group_scan.hlsli"

[numthreads(FLUID_SCAN_BLOCK, 1, 1)]
void main(uint3 id : SV_DispatchThreadID, uint3 lid3 : SV_GroupThreadID, uint3 group : SV_GroupID) {
  uint c = id.x, lid = lid3.x;
  uint2 v = c < S.brick_dims.w ? scan_in[c] : uint2(0u, 0u);
  uint2 total;
  uint2 before = group_exclusive_scan(lid, v, total);
  if (c < S.brick_dims.w) scan_out[c] = before;
  if (lid == 0u) scan_sums[group.x] = total;
}
