// Counting sort, step 2c: add each block's offset, giving the index of each cell's first particle.
#include "common.hlsli"
StructuredBuffer<uint> block_sums : FLUID_SRV(FLUID_SLOT_BLOCK_SUMS);
RWBuffer<uint> cell_start : FLUID_UAV(FLUID_SLOT_CELL_START, 0);

[numthreads(FLUID_GROUP_CELLS, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint c = id.x;
  if (c < P.grid_dims.w) cell_start[c] += block_sums[c / kScanBlock];
}
