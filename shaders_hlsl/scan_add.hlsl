// Prefix sum, step c (scan.hlsli): add each block's offset. The grid's: the index of each cell's
// first particle.
#include "scan.hlsli"
StructuredBuffer<FLUID_SCAN_TYPE> scan_sums : FLUID_SRV(FLUID_SLOT_SCAN_BLOCK_SUMS);
FLUID_SCAN_PREFIX scan_out : FLUID_UAV(FLUID_SLOT_SCAN_OUT, 0);

[numthreads(FLUID_GROUP_CELLS, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint c = id.x;
  if (c < scan_count()) scan_out[c] += scan_sums[c / kScanBlock];
}
