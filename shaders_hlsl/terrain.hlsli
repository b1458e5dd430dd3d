// terrain.hlsli - height and normal lookups in the terrain's maps, and the ground's share of the
// density. Mirrors shaders_glsl/terrain.glsl (and so core/src/terrain.cpp, sample_height and
// sample_normal) step for step. Needs the Heights and Normals buffers declared by the including
// shader as `heights` and `normals` (SRVs: no pass writes them).
#ifndef FLUID_TERRAIN_HLSLI
#define FLUID_TERRAIN_HLSLI

// Bilinear weights between texel centres, clamped to the edge: texel (i, k) has its centre at
// min + texel * (i + 1/2, k + 1/2).
void terrain_texels(float2 p, out uint i0, out uint i1, out uint k0, out uint k1, out float2 f) {
  uint nx = P.terrain_dims.x, nz = P.terrain_dims.y;
  float2 u = (p - P.terrain_box.xy) * P.terrain_texel.zw - 0.5;
  u = clamp(u, float2(0.0, 0.0), float2(float(nx - 1u), float(nz - 1u)));
  i0 = nx > 1u ? min(uint(floor(u.x)), nx - 2u) : 0u;
  k0 = nz > 1u ? min(uint(floor(u.y)), nz - 2u) : 0u;
  i1 = min(i0 + 1u, nx - 1u);
  k1 = min(k0 + 1u, nz - 1u);
  f = u - float2(float(i0), float(k0));
}

// lerp is GLSL's mix: glslang emits the same FMix for both.
float terrain_height(float2 p) {
  uint i0, i1, k0, k1;
  float2 f;
  terrain_texels(p, i0, i1, k0, k1, f);
  uint nx = P.terrain_dims.x;
  float a = lerp(heights[i0 + nx * k0], heights[i1 + nx * k0], f.x);
  float b = lerp(heights[i0 + nx * k1], heights[i1 + nx * k1], f.x);
  return lerp(a, b, f.y);
}

float3 terrain_normal(float2 p) {
  uint i0, i1, k0, k1;
  float2 f;
  terrain_texels(p, i0, i1, k0, k1, f);
  uint nx = P.terrain_dims.x;
  float3 a = lerp(normals[i0 + nx * k0].xyz, normals[i1 + nx * k0].xyz, f.x);
  float3 b = lerp(normals[i0 + nx * k1].xyz, normals[i1 + nx * k1].xyz, f.x);
  return normalize(lerp(a, b, f.y));
}

// Height above the contact surface, the terrain raised by half the lift terrain_eps (negative:
// in contact). Corrected particles go to terrain + terrain_eps, so the half left over absorbs the
// float rounding of a height test.
float terrain_clearance(float3 x) { return x.y - terrain_height(x.xz) - 0.5 * P.terrain_eps; }

// The ground's share of a particle's density, as the box walls' (common.hlsli, wall_share): the
// map's local plane at distance d = (y - H) n_y, treated as liquid at rest density beyond it.
// Mirrors kernels::terrain_share.
float terrain_share(float3 x, out float3 grad) {
  float3 n = terrain_normal(x.xz);
  float d = max(x.y - terrain_height(x.xz), 0.0) * n.y;
  grad = P.wall_scale * wall_slope(d) * n;
  return P.wall_scale * wall_fraction(d);
}

#endif  // FLUID_TERRAIN_HLSLI
