#version 450
#extension GL_GOOGLE_include_directive : require
// Surface, step 6: per corner of a marked brick, the vertices it owns (its crossed +x, +y, +z
// edges) and the triangles of the cube whose lowest corner it is (Lorensen and Cline's table);
// their exclusive prefix sum within the brick, and the brick's totals. The case and the crossed
// edges are kept for the generation pass.
#include "common.glsl"
layout(std430, binding = FLUID_SLOT_BRICK_SLOT) readonly buffer BrickSlot { uint brick_slot[]; };
layout(std430, binding = FLUID_SLOT_FIELD) readonly buffer Field { float field[]; };
#define FLUID_SURFACE_LOOKUP
#include "surface.glsl"
layout(local_size_x = FLUID_GROUP_BRICK) in;
layout(std430, binding = FLUID_SLOT_MC_TABLES) readonly buffer Tables { McTables tables; };
layout(std430, binding = FLUID_SLOT_ACTIVE) readonly buffer Active { uint marked_bricks[]; };
layout(std430, binding = FLUID_SLOT_ITEMS) writeonly buffer Items { uvec2 items[]; };
layout(std430, binding = FLUID_SLOT_CASES) writeonly buffer Cases { uint cases[]; };
layout(std430, binding = FLUID_SLOT_TOTALS) writeonly buffer Totals { uvec2 totals[]; };

shared uvec2 tmp[FLUID_GROUP_BRICK];

void main() {
  uint slot = gl_WorkGroupID.x, l = gl_LocalInvocationID.x;
  uvec3 c = brick_coord(marked_bricks[slot]) * FLUID_BRICK + local_coord(l);
  uvec2 v = uvec2(0u);
  uint code = 0u;
  if (corner_inside(ivec3(c))) {
    uint crossed = crossed_edges(c);
    v.x = bitCount(crossed);
    code = crossed << 8u;
    if (cube_inside(c)) {
      uint cube = cube_case(c);
      code |= cube;
      uint n = 0u;
      while (n < 15u && tables.tri_table[16u * cube + n] >= 0) n += 3u;
      v.y = n / 3u;
    }
  }
  cases[slot * FLUID_GROUP_BRICK + l] = code;
  tmp[l] = v;
  barrier();
  for (uint off = 1u; off < FLUID_GROUP_BRICK; off <<= 1u) {
    uvec2 add = l >= off ? tmp[l - off] : uvec2(0u);
    barrier();
    tmp[l] += add;
    barrier();
  }
  items[slot * FLUID_GROUP_BRICK + l] = tmp[l] - v;
  if (l == FLUID_GROUP_BRICK - 1u) totals[slot] = tmp[l];
}
