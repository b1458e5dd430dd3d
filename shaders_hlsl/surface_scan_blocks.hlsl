// Surface prefix sum, step b: exclusive prefix sum of the block totals, in place, by one group
// walking them FLUID_SCAN_BLOCK at a time with a running carry.
#include "common.hlsli"
#include "surface.hlsli"
RWStructuredBuffer<uint2> scan_sums : FLUID_UAV(FLUID_SLOT_SCAN_SUMS, 0);

#define FLUID_SCAN_TYPE uint2
#define FLUID_SCAN_SIZE FLUID_SCAN_BLOCK
#include "group_scan.hlsli"

[numthreads(FLUID_SCAN_BLOCK, 1, 1)]
void main(uint3 lid3 : SV_GroupThreadID) {
  uint lid = lid3.x;
  uint2 carry = uint2(0u, 0u);
  for (uint base = 0u; base < S.n_scan_blocks; base += kScanBlock) {
    uint b = base + lid;
    uint2 v = b < S.n_scan_blocks ? scan_sums[b] : uint2(0u, 0u);
    uint2 total;
    uint2 before = group_exclusive_scan(lid, v, total);
    if (b < S.n_scan_blocks) scan_sums[b] = carry + before;
    carry += total;
    GroupMemoryBarrierWithGroupSync();  // everyone has read the scan before the next chunk overwrites it
  }
}
