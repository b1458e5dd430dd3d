// Counting sort, step 2a: exclusive prefix sum of the cell counts within each block of
// FLUID_SCAN_BLOCK cells (Hillis-Steele in shared memory); each block's total to block_sums.
#include "common.hlsli"
StructuredBuffer<uint> cell_count : FLUID_SRV(FLUID_SLOT_CELL_COUNT);
RWStructuredBuffer<uint> cell_start : FLUID_UAV(FLUID_SLOT_CELL_START, 0);
RWStructuredBuffer<uint> block_sums : FLUID_UAV(FLUID_SLOT_BLOCK_SUMS, 1);

groupshared uint tmp[FLUID_SCAN_BLOCK];

[numthreads(FLUID_SCAN_BLOCK, 1, 1)]
void main(uint3 id : SV_DispatchThreadID, uint3 lid3 : SV_GroupThreadID, uint3 group : SV_GroupID) {
  uint c = id.x, lid = lid3.x;
  uint v = c < P.grid_dims.w ? cell_count[c] : 0u;
  tmp[lid] = v;
  GroupMemoryBarrierWithGroupSync();
  for (uint off = 1u; off < kScanBlock; off <<= 1u) {
    uint add = lid >= off ? tmp[lid - off] : 0u;
    GroupMemoryBarrierWithGroupSync();
    tmp[lid] += add;
    GroupMemoryBarrierWithGroupSync();
  }
  if (c < P.grid_dims.w) cell_start[c] = tmp[lid] - v;
  if (lid == kScanBlock - 1u) block_sums[group.x] = tmp[lid];
}
