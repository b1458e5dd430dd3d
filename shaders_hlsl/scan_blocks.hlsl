// Prefix sum, step b (scan.hlsli): the exclusive prefix sum of the block totals, in place, by one
// group that walks them FLUID_SCAN_BLOCK at a time with a running carry (any number of blocks).
#include "scan.hlsli"
RWStructuredBuffer<FLUID_SCAN_TYPE> scan_sums : FLUID_UAV(FLUID_SLOT_SCAN_BLOCK_SUMS, 0);
#include "group_scan.hlsli"

[numthreads(FLUID_SCAN_BLOCK, 1, 1)]
void main(uint3 lid3 : SV_GroupThreadID) {
  uint lid = lid3.x;
  FLUID_SCAN_TYPE carry = (FLUID_SCAN_TYPE)0u;
  for (uint base = 0u; base < scan_blocks(); base += kScanBlock) {
    uint b = base + lid;
    FLUID_SCAN_TYPE v = b < scan_blocks() ? scan_sums[b] : (FLUID_SCAN_TYPE)0u;
    FLUID_SCAN_TYPE total;
    FLUID_SCAN_TYPE before = group_exclusive_scan(lid, v, total);
    if (b < scan_blocks()) scan_sums[b] = carry + before;
    carry += total;
    GroupMemoryBarrierWithGroupSync();  // everyone has read the scan before the next chunk overwrites it
  }
}
