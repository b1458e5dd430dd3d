// Surface, step 4: the marked bricks, listed by slot (the exclusive prefix sum of the marks),
// and the arguments of the indirect dispatches and draw; the totals are reset for the
// generation pass to write.
#include "common.hlsli"
#include "surface.hlsli"
StructuredBuffer<uint2> brick_flags : FLUID_SRV(FLUID_SLOT_BRICK_FLAGS);
StructuredBuffer<uint2> slot_scan : FLUID_SRV(FLUID_SLOT_SCAN_OUT);
RWBuffer<uint> brick_slot : FLUID_UAV(FLUID_SLOT_BRICK_SLOT, 0);
RWStructuredBuffer<uint> marked_bricks : FLUID_UAV(FLUID_SLOT_ACTIVE, 1);
RWStructuredBuffer<SurfaceCounts> counts : FLUID_UAV(FLUID_SLOT_SURF_COUNTS, 2);

[numthreads(FLUID_GROUP_CELLS, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint b = id.x;
  if (b >= S.brick_dims.w) return;
  bool marked = brick_flags[b].x != 0u;
  uint slot = slot_scan[b].x;
  brick_slot[b] = marked ? slot : FLUID_NO_SLOT;
  if (marked) marked_bricks[slot] = b;
  if (b == S.brick_dims.w - 1u) {
    uint n = slot + (marked ? 1u : 0u);
    counts[0].dispatch = uint4(n, 1u, 1u, n);
    counts[0].draw = uint4(n * kGroupBrick, 1u, 0u, 0u);
    counts[0].n_vertices = 0u;
    counts[0].n_triangles = 0u;
    counts[0].draw_indexed = uint4(0u, 1u, 0u, 0u);
    counts[0].indexed_tail = uint4(0u, 0u, 0u, 0u);
  }
}
