// Surface, step 8: the mesh. Each corner of a marked brick writes the vertices of its crossed
// edges (welded: every edge has one owner) at t = (iso - v0) / (v1 - v0), clamped to
// [min_t, 1 - min_t], with the normal -grad(phi) (surface.hlsli, edge_vertex_data); each cube
// writes its triangles, naming the vertices of its edges through their owners' offsets.
// Nothing is written beyond the buffers' capacities: the totals tell the host to grow them and
// run this pass again. marching_cubes() in surface.cpp is its reference.
#include "common.hlsli"
Buffer<uint> brick_slot : FLUID_SRV(FLUID_SLOT_BRICK_SLOT);
Buffer<float> field : FLUID_SRV(FLUID_SLOT_FIELD);
#define FLUID_SURFACE_LOOKUP
#include "surface.hlsli"
StructuredBuffer<int> tri_table : FLUID_SRV(FLUID_SLOT_MC_TABLES);  // McTables::tri_table
StructuredBuffer<uint> marked_bricks : FLUID_SRV(FLUID_SLOT_ACTIVE);
Buffer<uint> items : FLUID_SRV(FLUID_SLOT_ITEMS);  // typed: an item's uint2 is texels 2k, 2k + 1
Buffer<uint> cases : FLUID_SRV(FLUID_SLOT_CASES);
StructuredBuffer<uint2> totals : FLUID_SRV(FLUID_SLOT_TOTALS);
StructuredBuffer<uint2> bases : FLUID_SRV(FLUID_SLOT_BASES);
RWStructuredBuffer<SurfaceVertex> vertices : FLUID_UAV(FLUID_SLOT_VERTICES, 1);
RWStructuredBuffer<uint> indices : FLUID_UAV(FLUID_SLOT_INDICES, 2);
RWStructuredBuffer<SurfaceCounts> counts : FLUID_UAV(FLUID_SLOT_SURF_COUNTS, 0);

// The first vertex and triangle of an item (a corner of a marked brick) in the whole mesh.
uint2 item_base(uint item) { return bases[item / kGroupBrick] + uint2(items[2u * item], items[2u * item + 1u]); }

// A crossed edge's lower corner has a value >= iso at one end, so it lies in a marked brick.
uint edge_vertex(uint3 c, uint e) {
  uint item = corner_item(c + edge_offset(e));
  uint axis = edge_axis(e);
  uint below = (cases[item] >> 8u) & ((1u << axis) - 1u);  // its crossed edges before this one
  return item_base(item).x + countbits(below);
}

// Corner l of the brick in `slot`: its vertices and its cube's triangles.
void generate(uint slot, uint l) {
  uint item = slot * kGroupBrick + l;
  uint code = cases[item], crossed = code >> 8u, cube = code & 0xffu;
  if (crossed == 0u && (cube == 0u || cube == 0xffu)) return;  // inside or outside the liquid
  uint3 c = brick_coord(marked_bricks[slot]) * kBrick + local_coord(l);
  uint2 base = item_base(item);

  uint vi = base.x;
  for (uint a = 0u; a < 3u; ++a) {
    if ((crossed & (1u << a)) == 0u) continue;
    if (vi < S.vertex_capacity) vertices[vi] = edge_vertex_data(c, a);
    ++vi;
  }

  uint ti = base.y;
  for (uint n = 0u; n < 15u && tri_table[16u * cube + n] >= 0; n += 3u, ++ti) {
    if (ti >= S.triangle_capacity) continue;
    for (uint k = 0u; k < 3u; ++k) indices[3u * ti + k] = edge_vertex(c, uint(tri_table[16u * cube + n + k]));
  }
}

// A thread takes a row of the brick's corners along x (FLUID_BRICK of them, FLUID_BRICK^2
// threads a brick), as the field pass: on lavapipe every invocation of a shader this size costs
// about 50 ns before it runs a line (docs/results.md), and most corners have nothing to write.
[numthreads(FLUID_GROUP_BRICK_ROWS, 1, 1)]
void main(uint3 lid3 : SV_GroupThreadID, uint3 group : SV_GroupID) {
  uint slot = group.x, t = lid3.x;
  if (slot == 0u && t == 0u) {
    uint last = S.brick_dims.w - 1u;
    uint2 total = bases[last] + totals[last];
    counts[0].n_vertices = total.x;
    counts[0].n_triangles = total.y;
    counts[0].draw_indexed = uint4(3u * total.y, 1u, 0u, 0u);  // a host's indexed draw (interop.h)
    counts[0].indexed_tail = uint4(0u, 0u, 0u, 0u);
  }
  for (uint x = 0u; x < kBrick; ++x) generate(slot, kBrick * t + x);  // local_linear(x, t % 4, t / 4)
}
