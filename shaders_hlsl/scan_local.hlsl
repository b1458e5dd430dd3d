// Prefix sum, step a (scan.hlsli): the exclusive prefix sum of the values within each block of
// FLUID_SCAN_BLOCK (group_scan.hlsli); each block's total to the block sums. The grid's: the
// cell counts into each cell's first particle (counting sort, step 2a).
#include "scan.hlsli"
FLUID_SCAN_VALUES scan_in : FLUID_SRV(FLUID_SLOT_SCAN_IN);
FLUID_SCAN_PREFIX scan_out : FLUID_UAV(FLUID_SLOT_SCAN_OUT, 0);
RWStructuredBuffer<FLUID_SCAN_TYPE> scan_sums : FLUID_UAV(FLUID_SLOT_SCAN_BLOCK_SUMS, 1);
#include "group_scan.hlsli"

[numthreads(FLUID_SCAN_BLOCK, 1, 1)]
void main(uint3 id : SV_DispatchThreadID, uint3 lid3 : SV_GroupThreadID, uint3 group : SV_GroupID) {
  uint c = id.x, lid = lid3.x;
  FLUID_SCAN_TYPE v = c < scan_count() ? scan_in[c] : (FLUID_SCAN_TYPE)0u;
  FLUID_SCAN_TYPE total;
  FLUID_SCAN_TYPE before = group_exclusive_scan(lid, v, total);
  if (c < scan_count()) scan_out[c] = before;
  if (lid == 0u) scan_sums[group.x] = total;
}
