// Counting sort, step 2b: exclusive prefix sum of the block totals, in place, by one group that
// walks them FLUID_SCAN_BLOCK at a time with a running carry (any number of blocks).
#include "common.hlsli"
RWStructuredBuffer<uint> block_sums : FLUID_UAV(FLUID_SLOT_BLOCK_SUMS, 0);

#define FLUID_SCAN_TYPE uint
#define FLUID_SCAN_SIZE FLUID_SCAN_BLOCK
#include "group_scan.hlsli"

[numthreads(FLUID_SCAN_BLOCK, 1, 1)]
void main(uint3 lid3 : SV_GroupThreadID) {
  uint lid = lid3.x;
  uint carry = 0u;
  for (uint base = 0u; base < P.n_scan_blocks; base += kScanBlock) {
    uint b = base + lid;
    uint v = b < P.n_scan_blocks ? block_sums[b] : 0u;
    uint total;
    uint before = group_exclusive_scan(lid, v, total);
    if (b < P.n_scan_blocks) block_sums[b] = carry + before;
    carry += total;
    GroupMemoryBarrierWithGroupSync();  // everyone has read the scan before the next chunk overwrites it
  }
}
