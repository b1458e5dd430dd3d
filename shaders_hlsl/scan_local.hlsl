// Counting sort, step 2a: exclusive prefix sum of the cell counts within each block of
// FLUID_SCAN_BLOCK cells (group_scan.hlsli); each block's total to block_sums.
#include "common.hlsli"
StructuredBuffer<uint> cell_count : FLUID_SRV(FLUID_SLOT_CELL_COUNT);
RWBuffer<uint> cell_start : FLUID_UAV(FLUID_SLOT_CELL_START, 0);
RWStructuredBuffer<uint> block_sums : FLUID_UAV(FLUID_SLOT_BLOCK_SUMS, 1);

#define FLUID_SCAN_TYPE uint
#define FLUID_SCAN_SIZE FLUID_SCAN_BLOCK
#include "group_scan.hlsli"

[numthreads(FLUID_SCAN_BLOCK, 1, 1)]
void main(uint3 id : SV_DispatchThreadID, uint3 lid3 : SV_GroupThreadID, uint3 group : SV_GroupID) {
  uint c = id.x, lid = lid3.x;
  uint v = c < P.grid_dims.w ? cell_count[c] : 0u;
  uint total;
  uint before = group_exclusive_scan(lid, v, total);
  if (c < P.grid_dims.w) cell_start[c] = before;
  if (lid == 0u) block_sums[group.x] = total;
}
