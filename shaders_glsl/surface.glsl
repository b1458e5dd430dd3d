// surface.glsl - the surface passes' grid (docs/method.md §3; core/include/fluid/surface.h): corners
// of the surface grid, their bricks of FLUID_BRICK^3 and the field looked up through the slot of
// a brick. Corner c of the grid lies at origin + cell c; brick b holds corners FLUID_BRICK b + l,
// l in [0, FLUID_BRICK)^3, at index l.x + 4 (l.y + 4 l.z) of its slot's 64 values.
#define S P.surface  // common.glsl's parameter block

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
  uint slot = texelFetch(brick_slot, int(brick_linear(c / FLUID_BRICK))).x;
  return slot == FLUID_NO_SLOT ? FLUID_NO_SLOT : slot * FLUID_GROUP_BRICK + local_linear(c % FLUID_BRICK);
}

float corner_value(uvec3 c) {
  uint item = corner_item(c);
  return item == FLUID_NO_SLOT ? 0.0 : texelFetch(field, int(item)).x;
}

// Case index of the cube with lowest corner c: bit i set when corner i (mc_tables.h order) is
// below the iso level.
// (Bit masks over i, as surface.hlsli's cube_corner.)
uvec3 cube_corner(uint i) { return uvec3((0x66u >> i) & 1u, (0xCCu >> i) & 1u, (0xF0u >> i) & 1u); }

uint cube_case(uvec3 c) {
  uint cube = 0u;
  for (uint i = 0u; i < 8u; ++i)
    if (corner_value(c + cube_corner(i)) < S.iso) cube |= 1u << i;
  return cube;
}

bool cube_inside(uvec3 c) { return all(lessThan(c + 1u, S.corner_dims.xyz)); }

vec3 corner_gradient(uvec3 c) {
  vec3 g = vec3(0.0);
  for (uint a = 0u; a < 3u; ++a) {
    uvec3 lo = c, hi = c;
    if (c[a] > 0u) lo[a] -= 1u;
    if (c[a] + 1u < S.corner_dims[a]) hi[a] += 1u;
    float span = float(hi[a] - lo[a]) * S.origin.w;
    if (span > 0.0) g[a] = (corner_value(hi) - corner_value(lo)) / span;
  }
  return g;
}

// The vertex on the crossed edge from corner c along axis a: at t = (iso - v0) / (v1 - v0),
// clamped to [min_t, 1 - min_t], with the normal -grad(phi) interpolated along the edge (zero
// where the field is flat); position.w holds the edge's key 3 c + a as uint bits.
SurfaceVertex edge_vertex_data(uvec3 c, uint a) {
  uvec3 d = uvec3(0u);
  d[a] = 1u;
  float v0 = corner_value(c), v1 = corner_value(c + d);
  float t = clamp((S.iso - v0) / (v1 - v0), S.min_t, 1.0 - S.min_t);
  vec3 g = mix(corner_gradient(c), corner_gradient(c + d), t);
  float len = length(g);
  SurfaceVertex v;
  v.position = vec4(mix(corner_position(c), corner_position(c + d), t), uintBitsToFloat(3u * corner_linear(c) + a));
  v.normal = vec4(len > 0.0 ? -g / len : vec3(0.0), 0.0);
  return v;
}

// Edge e of a cube (mc_tables.h numbering) as its lower corner's offset and axis (bit masks, as
// surface.hlsli's edge_offset and edge_axis).
uvec3 edge_offset(uint e) { return uvec3((0x622u >> e) & 1u, (0xC44u >> e) & 1u, (0x0F0u >> e) & 1u); }
uint edge_axis(uint e) { return e < 8u ? (e & 1u) : 2u; }

#endif
