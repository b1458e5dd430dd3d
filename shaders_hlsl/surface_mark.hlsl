// Surface, step 2: each particle marks the bricks holding a corner within h of it, and the
// bricks one corner below those (the lowest corner of a cube names the brick that processes the
// cube). The range is widened by one corner on each side against float rounding: marking too
// much costs a little work, marking too little would lose triangles.
#include "common.hlsli"
#include "surface.hlsli"
// The particles in cell order (the surface's grid passes ran just before): the same set as
// `particles`, fetched as texels (common.hlsli).
Buffer<float4> sorted : FLUID_SRV(FLUID_SLOT_SORTED);
StructuredBuffer<StepState> step_state : FLUID_SRV(FLUID_SLOT_STEP);
RWStructuredBuffer<uint2> brick_flags : FLUID_UAV(FLUID_SLOT_BRICK_FLAGS, 0);

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint i = id.x;
  if (i >= step_state[0].n_active) return;
  float3 x = position_of(sorted, i);
  if (any_non_finite(x)) return;
  float3 lo = floor((x - P.h - S.origin.xyz) / S.origin.w) - 2.0;  // -1 for the cube, -1 for rounding
  float3 hi = floor((x + P.h - S.origin.xyz) / S.origin.w) + 1.0;
  float3 top = float3(S.corner_dims.xyz) - 1.0;
  if (any(hi < float3(0.0, 0.0, 0.0)) || any(lo > top)) return;
  uint3 blo = uint3(clamp(lo, float3(0.0, 0.0, 0.0), top)) / kBrick;
  uint3 bhi = uint3(clamp(hi, float3(0.0, 0.0, 0.0), top)) / kBrick;
  for (uint bz = blo.z; bz <= bhi.z; ++bz)
    for (uint by = blo.y; by <= bhi.y; ++by)
      for (uint bx = blo.x; bx <= bhi.x; ++bx) brick_flags[brick_linear(uint3(bx, by, bz))] = uint2(1u, 0u);
}
