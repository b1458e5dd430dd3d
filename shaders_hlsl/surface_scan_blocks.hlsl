// Surface prefix sum, step b: exclusive prefix sum of the block totals, in place, by one group
// walking them FLUID_SCAN_BLOCK at a time with a running carry.
#include "common.hlsli"
#include "surface.hlsli"
RWStructuredBuffer<uint2> scan_sums : FLUID_UAV(FLUID_SLOT_SCAN_SUMS, 0);

groupshared uint2 tmp[FLUID_SCAN_BLOCK];

[numthreads(FLUID_SCAN_BLOCK, 1, 1)]
void main(uint3 lid3 : SV_GroupThreadID) {
  uint lid = lid3.x;
  uint2 carry = uint2(0u, 0u);
  for (uint base = 0u; base < S.n_scan_blocks; base += kScanBlock) {
    uint b = base + lid;
    uint2 v = b < S.n_scan_blocks ? scan_sums[b] : uint2(0u, 0u);
    tmp[lid] = v;
    GroupMemoryBarrierWithGroupSync();
    for (uint off = 1u; off < kScanBlock; off <<= 1u) {
      uint2 add = lid >= off ? tmp[lid - off] : uint2(0u, 0u);
      GroupMemoryBarrierWithGroupSync();
      tmp[lid] += add;
      GroupMemoryBarrierWithGroupSync();
    }
    if (b < S.n_scan_blocks) scan_sums[b] = carry + tmp[lid] - v;
    carry += tmp[kScanBlock - 1u];
    GroupMemoryBarrierWithGroupSync();
  }
}
