#version 450
#extension GL_GOOGLE_include_directive : require
// Surface, step 8: the mesh. Each corner of a marked brick writes the vertices of its crossed
// edges (welded: every edge has one owner) at t = (iso - v0) / (v1 - v0), clamped to
// [min_t, 1 - min_t], with the normal -grad(phi) (surface.glsl, edge_vertex_data); each cube
// writes its triangles, naming the vertices of its edges through their owners' offsets.
// Nothing is written beyond the buffers' capacities: the totals tell the host to grow them and
// run this pass again. marching_cubes() in surface.cpp is its reference.
#include "common.glsl"
layout(std430, binding = FLUID_SLOT_BRICK_SLOT) readonly buffer BrickSlot { uint brick_slot[]; };
layout(std430, binding = FLUID_SLOT_FIELD) readonly buffer Field { float field[]; };
#define FLUID_SURFACE_LOOKUP
#include "surface.glsl"
layout(local_size_x = FLUID_GROUP_BRICK) in;
layout(std430, binding = FLUID_SLOT_MC_TABLES) readonly buffer Tables { McTables tables; };
layout(std430, binding = FLUID_SLOT_ACTIVE) readonly buffer Active { uint marked_bricks[]; };
layout(std430, binding = FLUID_SLOT_ITEMS) readonly buffer Items { uvec2 items[]; };
layout(std430, binding = FLUID_SLOT_CASES) readonly buffer Cases { uint cases[]; };
layout(std430, binding = FLUID_SLOT_TOTALS) readonly buffer Totals { uvec2 totals[]; };
layout(std430, binding = FLUID_SLOT_BASES) readonly buffer Bases { uvec2 bases[]; };
layout(std430, binding = FLUID_SLOT_VERTICES) writeonly buffer Vertices { SurfaceVertex vertices[]; };
layout(std430, binding = FLUID_SLOT_INDICES) writeonly buffer Indices { uint indices[]; };
layout(std430, binding = FLUID_SLOT_SURF_COUNTS) buffer Counts { SurfaceCounts counts; };

// The first vertex and triangle of an item (a corner of a marked brick) in the whole mesh.
uvec2 item_base(uint item) { return bases[item / FLUID_GROUP_BRICK] + items[item]; }

// A crossed edge's lower corner has a value >= iso at one end, so it lies in a marked brick.
uint edge_vertex(uvec3 c, uint e) {
  uint item = corner_item(c + kEdge[e].xyz);
  uint axis = kEdge[e].w;
  uint below = (cases[item] >> 8u) & ((1u << axis) - 1u);  // its crossed edges before this one
  return item_base(item).x + bitCount(below);
}

void main() {
  uint slot = gl_WorkGroupID.x, l = gl_LocalInvocationID.x;
  if (slot == 0u && l == 0u) {
    uint last = S.brick_dims.w - 1u;
    uvec2 total = bases[last] + totals[last];
    counts.n_vertices = total.x;
    counts.n_triangles = total.y;
  }
  uint item = slot * FLUID_GROUP_BRICK + l;
  uint code = cases[item], crossed = code >> 8u, cube = code & 0xffu;
  if (crossed == 0u && (cube == 0u || cube == 0xffu)) return;  // inside or outside the liquid
  uvec3 c = brick_coord(marked_bricks[slot]) * FLUID_BRICK + local_coord(l);
  uvec2 base = item_base(item);

  uint vi = base.x;
  for (uint a = 0u; a < 3u; ++a) {
    if ((crossed & (1u << a)) == 0u) continue;
    if (vi < S.vertex_capacity) vertices[vi] = edge_vertex_data(c, a);
    ++vi;
  }

  uint ti = base.y;
  for (uint n = 0u; n < 15u && tables.tri_table[16u * cube + n] >= 0; n += 3u, ++ti) {
    if (ti >= S.triangle_capacity) continue;
    for (uint k = 0u; k < 3u; ++k) indices[3u * ti + k] = edge_vertex(c, uint(tables.tri_table[16u * cube + n + k]));
  }
}
