// surface.glsl - the surface passes' grid (METHOD.md §3; core/include/fluid/surface.h): corners
// of the surface grid, their bricks of FLUID_BRICK^3 and the field looked up through the slot of
// a brick. Corner c of the grid lies at origin + cell c; brick b holds corners FLUID_BRICK b + l,
// l in [0, FLUID_BRICK)^3, at index l.x + 4 (l.y + 4 l.z) of its slot's 64 values.
layout(std140, binding = FLUID_SLOT_SURF_PARAMS) uniform SurfaceBlock { SurfaceParams S; };

uint brick_linear(uvec3 b) { return b.x + S.brick_dims.x * (b.y + S.brick_dims.y * b.z); }

uvec3 brick_coord(uint b) {
  return uvec3(b % S.brick_dims.x, (b / S.brick_dims.x) % S.brick_dims.y, b / (S.brick_dims.x * S.brick_dims.y));
}

uvec3 local_coord(uint l) { return uvec3(l % FLUID_BRICK, (l / FLUID_BRICK) % FLUID_BRICK, l / (FLUID_BRICK * FLUID_BRICK)); }
uint local_linear(uvec3 l) { return l.x + FLUID_BRICK * (l.y + FLUID_BRICK * l.z); }

bool corner_inside(ivec3 c) { return all(greaterThanEqual(c, ivec3(0))) && all(lessThan(c, ivec3(S.corner_dims.xyz))); }

uint corner_linear(uvec3 c) { return c.x + S.corner_dims.x * (c.y + S.corner_dims.y * c.z); }

vec3 corner_position(uvec3 c) { return S.origin.xyz + S.origin.w * vec3(c); }

#ifdef FLUID_SURFACE_LOOKUP
// The slot-major index of corner c's value, or FLUID_NO_SLOT where its brick is not marked
// (no particle within h: the field is exactly 0 there).
uint corner_item(uvec3 c) {
  uint slot = brick_slot[brick_linear(c / FLUID_BRICK)];
  return slot == FLUID_NO_SLOT ? FLUID_NO_SLOT : slot * FLUID_GROUP_BRICK + local_linear(c % FLUID_BRICK);
}

float corner_value(uvec3 c) {
  uint item = corner_item(c);
  return item == FLUID_NO_SLOT ? 0.0 : field[item];
}

// Case index of the cube with lowest corner c: bit i set when corner i (mc_tables.h order) is
// below the iso level.
const uvec3 kCubeCorner[8] = uvec3[8](uvec3(0, 0, 0), uvec3(1, 0, 0), uvec3(1, 1, 0), uvec3(0, 1, 0),
                                      uvec3(0, 0, 1), uvec3(1, 0, 1), uvec3(1, 1, 1), uvec3(0, 1, 1));

uint cube_case(uvec3 c) {
  uint cube = 0u;
  for (uint i = 0u; i < 8u; ++i)
    if (corner_value(c + kCubeCorner[i]) < S.iso) cube |= 1u << i;
  return cube;
}

bool cube_inside(uvec3 c) { return all(lessThan(c + 1u, S.corner_dims.xyz)); }

// The crossed edges of corner c along +x, +y, +z (bits 0, 1, 2): one vertex each.
uint crossed_edges(uvec3 c) {
  bool in0 = corner_value(c) >= S.iso;
  uint bits = 0u;
  for (uint a = 0u; a < 3u; ++a) {
    uvec3 d = uvec3(0u);
    d[a] = 1u;
    if (c[a] + 1u < S.corner_dims[a] && (corner_value(c + d) >= S.iso) != in0) bits |= 1u << a;
  }
  return bits;
}
#endif
