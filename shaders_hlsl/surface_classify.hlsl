// Surface, step 6: per corner of a marked brick, the vertices it owns (its crossed +x, +y, +z
// edges) and the triangles of the cube whose lowest corner it is (Lorensen and Cline's table);
// their exclusive prefix sum within the brick, and the brick's totals. The case and the crossed
// edges are kept for the generation pass.
#include "common.hlsli"
StructuredBuffer<uint> brick_slot : FLUID_SRV(FLUID_SLOT_BRICK_SLOT);
StructuredBuffer<float> field : FLUID_SRV(FLUID_SLOT_FIELD);
#define FLUID_SURFACE_LOOKUP
#include "surface.hlsli"
StructuredBuffer<int> tri_table : FLUID_SRV(FLUID_SLOT_MC_TABLES);  // McTables::tri_table
StructuredBuffer<uint> marked_bricks : FLUID_SRV(FLUID_SLOT_ACTIVE);
RWStructuredBuffer<uint2> items : FLUID_UAV(FLUID_SLOT_ITEMS, 0);
RWStructuredBuffer<uint> cases : FLUID_UAV(FLUID_SLOT_CASES, 1);
RWStructuredBuffer<uint2> totals : FLUID_UAV(FLUID_SLOT_TOTALS, 2);

groupshared uint2 tmp[FLUID_GROUP_BRICK];

[numthreads(FLUID_GROUP_BRICK, 1, 1)]
void main(uint3 lid3 : SV_GroupThreadID, uint3 group : SV_GroupID) {
  uint slot = group.x, l = lid3.x;
  uint3 c = brick_coord(marked_bricks[slot]) * kBrick + local_coord(l);
  uint2 v = uint2(0u, 0u);
  uint code = 0u;
  if (corner_inside(int3(c))) {
    uint crossed = crossed_edges(c);
    v.x = countbits(crossed);
    code = crossed << 8u;
    if (cube_inside(c)) {
      uint cube = cube_case(c);
      code |= cube;
      uint n = 0u;
      while (n < 15u && tri_table[16u * cube + n] >= 0) n += 3u;
      v.y = n / 3u;
    }
  }
  cases[slot * kGroupBrick + l] = code;
  tmp[l] = v;
  GroupMemoryBarrierWithGroupSync();
  for (uint off = 1u; off < kGroupBrick; off <<= 1u) {
    uint2 add = l >= off ? tmp[l - off] : uint2(0u, 0u);
    GroupMemoryBarrierWithGroupSync();
    tmp[l] += add;
    GroupMemoryBarrierWithGroupSync();
  }
  items[slot * kGroupBrick + l] = tmp[l] - v;
  if (l == kGroupBrick - 1u) totals[slot] = tmp[l];
}
