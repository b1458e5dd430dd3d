// surface.hlsli - the surface passes' grid (docs/method.md §3; core/include/fluid/surface.h): corners
// of the surface grid, their bricks of FLUID_BRICK^3 and the field looked up through the slot of
// a brick. Corner c of the grid lies at origin + cell c; brick b holds corners FLUID_BRICK b + l,
// l in [0, FLUID_BRICK)^3, at index l.x + 4 (l.y + 4 l.z) of its slot's 64 values. The
// geometry route's GLSL stage has its own copy (shaders_glsl/surface.glsl), step for step.
#ifndef FLUID_SURFACE_HLSLI
#define FLUID_SURFACE_HLSLI

#define S P.surface  // common.hlsli's parameter block

uint brick_linear(uint3 b) { return b.x + S.brick_dims.x * (b.y + S.brick_dims.y * b.z); }

uint3 brick_coord(uint b) {
  return uint3(b % S.brick_dims.x, (b / S.brick_dims.x) % S.brick_dims.y, b / (S.brick_dims.x * S.brick_dims.y));
}

uint3 local_coord(uint l) { return uint3(l % kBrick, (l / kBrick) % kBrick, l / (kBrick * kBrick)); }
uint local_linear(uint3 l) { return l.x + kBrick * (l.y + kBrick * l.z); }

bool corner_inside(int3 c) { return all(c >= int3(0, 0, 0)) && all(c < int3(S.corner_dims.xyz)); }

uint corner_linear(uint3 c) { return c.x + S.corner_dims.x * (c.y + S.corner_dims.y * c.z); }

float3 corner_position(uint3 c) { return S.origin.xyz + S.origin.w * float3(c); }

#ifdef FLUID_SURFACE_LOOKUP
// Needs `brick_slot` and `field` declared by the including shader.

// The slot-major index of corner c's value, or FLUID_NO_SLOT where its brick is not marked
// (no particle within h: the field is exactly 0 there).
uint corner_item(uint3 c) {
  uint slot = brick_slot[brick_linear(c / kBrick)];
  return slot == FLUID_NO_SLOT ? FLUID_NO_SLOT : slot * kGroupBrick + local_linear(c % kBrick);
}

float corner_value(uint3 c) {
  uint item = corner_item(c);
  return item == FLUID_NO_SLOT ? 0.0 : field[item];
}

// Case index of the cube with lowest corner c: bit i set when corner i (mc_tables.h order) is
// below the iso level.
// Corner i of a cube (mc_tables.h order): (0,0,0), (1,0,0), (1,1,0), (0,1,0), (0,0,1), (1,0,1),
// (1,1,1), (0,1,1), as bit masks over i. (Bits, not a constant array: lavapipe materialises a
// dynamically indexed constant array in every invocation, run or not: 30 ns each, docs/results.md.)
uint3 cube_corner(uint i) { return uint3((0x66u >> i) & 1u, (0xCCu >> i) & 1u, (0xF0u >> i) & 1u); }

uint cube_case(uint3 c) {
  uint cube = 0u;
  for (uint i = 0u; i < 8u; ++i)
    if (corner_value(c + cube_corner(i)) < S.iso) cube |= 1u << i;
  return cube;
}

bool cube_inside(uint3 c) { return all(c + 1u < S.corner_dims.xyz); }

float3 corner_gradient(uint3 c) {
  float3 g = float3(0.0, 0.0, 0.0);
  for (uint a = 0u; a < 3u; ++a) {
    uint3 lo = c, hi = c;
    if (c[a] > 0u) lo -= axis_step(a);
    if (c[a] + 1u < S.corner_dims[a]) hi += axis_step(a);
    float span = float(hi[a] - lo[a]) * S.origin.w;
    if (span > 0.0) g = with_component(g, a, (corner_value(hi) - corner_value(lo)) / span);
  }
  return g;
}

// The vertex on the crossed edge from corner c along axis a: at t = (iso - v0) / (v1 - v0),
// clamped to [min_t, 1 - min_t], with the normal -grad(phi) interpolated along the edge (zero
// where the field is flat); position.w holds the edge's key 3 c + a as uint bits.
SurfaceVertex edge_vertex_data(uint3 c, uint a) {
  uint3 d = axis_step(a);
  float v0 = corner_value(c), v1 = corner_value(c + d);
  float t = clamp((S.iso - v0) / (v1 - v0), S.min_t, 1.0 - S.min_t);
  float3 g = lerp(corner_gradient(c), corner_gradient(c + d), t);
  float len = length(g);
  SurfaceVertex v;
  v.position = float4(lerp(corner_position(c), corner_position(c + d), t), asfloat(3u * corner_linear(c) + a));
  v.normal = float4(len > 0.0 ? -g / len : float3(0.0, 0.0, 0.0), 0.0);
  return v;
}

// Edge e of a cube (mc_tables.h numbering) as its lower corner's offset and axis: edges 0-7 run
// along x and y in turn at the four corners (0,0,0), (1,0,0), (0,1,0), (0,0,0) of the bottom face
// and then of the top one, edges 8-11 along z from (0,0,0), (1,0,0), (1,1,0), (0,1,0). (Bit masks
// over e, for the reason of cube_corner.)
uint3 edge_offset(uint e) { return uint3((0x622u >> e) & 1u, (0xC44u >> e) & 1u, (0x0F0u >> e) & 1u); }
uint edge_axis(uint e) { return e < 8u ? (e & 1u) : 2u; }

#endif  // FLUID_SURFACE_LOOKUP
#endif  // FLUID_SURFACE_HLSLI
