// Surface, step 6: per corner of a marked brick, the vertices it owns (its crossed +x, +y, +z
// edges) and the triangles of the cube whose lowest corner it is (Lorensen and Cline's table);
// their exclusive prefix sum within the brick, and the brick's totals. The case and the crossed
// edges are kept for the generation pass.
#include "common.hlsli"
Buffer<uint> brick_slot : FLUID_SRV(FLUID_SLOT_BRICK_SLOT);
Buffer<float> field : FLUID_SRV(FLUID_SLOT_FIELD);
#define FLUID_SURFACE_LOOKUP
#include "surface.hlsli"
StructuredBuffer<int> tri_table : FLUID_SRV(FLUID_SLOT_MC_TABLES);  // McTables::tri_table
StructuredBuffer<uint> marked_bricks : FLUID_SRV(FLUID_SLOT_ACTIVE);
RWBuffer<uint> items : FLUID_UAV(FLUID_SLOT_ITEMS, 0);  // typed: an item's uint2 is texels 2k, 2k + 1
RWBuffer<uint> cases : FLUID_UAV(FLUID_SLOT_CASES, 2);
RWStructuredBuffer<uint2> totals : FLUID_UAV(FLUID_SLOT_TOTALS, 1);

#if FLUID_BRICK != 4
#error "main() below takes rows of four corners"
#endif
#define FLUID_SCAN_TYPE uint2
#define FLUID_SCAN_SIZE FLUID_GROUP_BRICK_ROWS
#include "group_scan.hlsli"

// Corner c's vertices and triangles (v) and its crossed edges and cube case (code).
uint2 classify(uint3 c, out uint code) {
  uint2 v = uint2(0u, 0u);
  code = 0u;
  if (corner_inside(int3(c))) {
    // The crossed +x, +y, +z edges (bits 0, 1, 2: one vertex each, where the neighbour is on the
    // grid) and cube_case(c), from the cube's eight corner values, each looked up once (c and its
    // +x, +y, +z neighbours serve both).
    float iso = S.iso, v0 = corner_value(c), vx = 0.0, vy = 0.0, vz = 0.0;
    bool3 on = c + 1u < S.corner_dims.xyz;  // the +x, +y, +z neighbour lies on the grid
    if (on.x) vx = corner_value(c + uint3(1u, 0u, 0u));
    if (on.y) vy = corner_value(c + uint3(0u, 1u, 0u));
    if (on.z) vz = corner_value(c + uint3(0u, 0u, 1u));
    bool in0 = v0 >= iso;
    uint crossed = (on.x && (vx >= iso) != in0 ? 1u : 0u) | (on.y && (vy >= iso) != in0 ? 2u : 0u) |
                   (on.z && (vz >= iso) != in0 ? 4u : 0u);
    v.x = countbits(crossed);
    code = crossed << 8u;
    if (all(on)) {  // cube_inside(c)
      float vxy = corner_value(c + uint3(1u, 1u, 0u)), vxz = corner_value(c + uint3(1u, 0u, 1u));
      float vyz = corner_value(c + uint3(0u, 1u, 1u)), vxyz = corner_value(c + uint3(1u, 1u, 1u));
      // bit i for corner i of surface.hlsli's cube_corner order below the iso level
      uint cube = (v0 < iso ? 1u : 0u) | (vx < iso ? 2u : 0u) | (vxy < iso ? 4u : 0u) | (vy < iso ? 8u : 0u) |
                  (vz < iso ? 16u : 0u) | (vxz < iso ? 32u : 0u) | (vxyz < iso ? 64u : 0u) | (vyz < iso ? 128u : 0u);
      code |= cube;
      uint n = 0u;
      while (n < 15u && tri_table[16u * cube + n] >= 0) n += 3u;
      v.y = n / 3u;
    }
  }
  return v;
}

void store_item(uint k, uint2 v) {
  items[2u * k] = v.x;
  items[2u * k + 1u] = v.y;
}

// A thread takes a row of the brick's corners along x (FLUID_BRICK of them, FLUID_BRICK^2
// threads a brick), as the field and generation passes (fewer invocations: docs/results.md); the
// rows' sums are scanned, each corner's offset is its row's plus those before it in the row.
[numthreads(FLUID_GROUP_BRICK_ROWS, 1, 1)]
void main(uint3 lid3 : SV_GroupThreadID, uint3 group : SV_GroupID) {
  uint slot = group.x, t = lid3.x;
  uint3 c0 = brick_coord(marked_bricks[slot]) * kBrick + uint3(0u, t % kBrick, t / kBrick);  // the row's first corner
  // The row's four corners (FLUID_BRICK is 4), written out: no array indexed at run time.
  uint base = slot * kGroupBrick + kBrick * t;  // the item of local_linear(0, t % 4, t / 4)
  uint code0, code1, code2, code3;
  uint2 v0 = classify(c0, code0), v1 = classify(c0 + uint3(1u, 0u, 0u), code1);
  uint2 v2 = classify(c0 + uint3(2u, 0u, 0u), code2), v3 = classify(c0 + uint3(3u, 0u, 0u), code3);
  cases[base] = code0;
  cases[base + 1u] = code1;
  cases[base + 2u] = code2;
  cases[base + 3u] = code3;
  uint2 total;
  uint2 before = group_exclusive_scan(t, v0 + v1 + v2 + v3, total);
  store_item(base, before);
  store_item(base + 1u, before + v0);
  store_item(base + 2u, before + v0 + v1);
  store_item(base + 3u, before + v0 + v1 + v2);
  if (t == 0u) totals[slot] = total;
}
