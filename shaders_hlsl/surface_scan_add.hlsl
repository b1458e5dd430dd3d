// Surface prefix sum, step c: add each block's offset.
#include "common.hlsli"
#include "surface.hlsli"
StructuredBuffer<uint2> scan_sums : FLUID_SRV(FLUID_SLOT_SCAN_SUMS);
RWStructuredBuffer<uint2> scan_out : FLUID_UAV(FLUID_SLOT_SCAN_OUT, 0);

[numthreads(FLUID_GROUP_CELLS, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint c = id.x;
  if (c < S.brick_dims.w) scan_out[c] += scan_sums[c / kScanBlock];
}
