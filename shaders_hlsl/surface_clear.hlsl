// Surface, step 1: unmark every brick and zero the slots' totals (the prefix sum over the slots
// reads all of them).
#include "common.hlsli"
#include "surface.hlsli"
RWStructuredBuffer<uint2> brick_flags : FLUID_UAV(FLUID_SLOT_BRICK_FLAGS, 0);
RWStructuredBuffer<uint2> totals : FLUID_UAV(FLUID_SLOT_TOTALS, 1);

[numthreads(FLUID_GROUP_CELLS, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint b = id.x;
  if (b >= S.brick_dims.w) return;
  brick_flags[b] = uint2(0u, 0u);
  totals[b] = uint2(0u, 0u);
}
