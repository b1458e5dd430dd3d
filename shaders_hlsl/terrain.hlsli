// terrain.hlsli - height and normal lookups in the terrain's maps, step for step as
// core/src/world/terrain.cpp's sample_height and sample_normal.
//
// The maps are 2D textures (texel (i, k) = the map's [i + nx k]) read through one sampler with
// point filtering, clamp-to-edge addressing and LOD 0: the lookups fetch the texels unfiltered
// and blend them here, in the reference's arithmetic (a linear filter's fixed-point weights, 8
// fractional bits in D3D11, would be far from it). The sampler's register is its slot less
// FLUID_SAMPLER_SLOT_BASE (interop.h: D3D11 has 16 sampler registers).
#ifndef FLUID_TERRAIN_HLSLI
#define FLUID_TERRAIN_HLSLI

Texture2D<float> heights_map : FLUID_SRV(FLUID_SLOT_HEIGHTS);   // R32_FLOAT
Texture2D<float4> normals_map : FLUID_SRV(FLUID_SLOT_NORMALS);  // R32G32B32A32_FLOAT (xyz)
SamplerState terrain_sampler : register(FLUID_PASTE(s, FLUID_SAMPLER_TERRAIN));

// Bilinear weights between texel centres, clamped to the edge: texel (i, k) has its centre at
// min + texel * (i + 1/2, k + 1/2). i1 = i0 + 1 and k1 = k0 + 1, except along an axis of one
// texel, where both are 0.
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

// The four heights of texels i0, i1 x k0, k1 in one gather at the corner the four share, at
// ((i0 + 1) / nx, (k0 + 1) / nz): half a texel from every centre, so the float rounding of the
// coordinate cannot move the 2 x 2 footprint. Gather's order: w = (i0, k0), z = (i1, k0),
// x = (i0, k1), y = (i1, k1). Along an axis of one texel the footprint's second texel is
// clamped to the first: i1 = i0 = 0, as terrain_texels gives. lerp is
// SPIR-V's FMix.
float terrain_height(float2 p) {
  uint i0, i1, k0, k1;
  float2 f;
  terrain_texels(p, i0, i1, k0, k1, f);
  float2 corner = float2(float(i0 + 1u) / float(P.terrain_dims.x), float(k0 + 1u) / float(P.terrain_dims.y));
  float4 h = heights_map.GatherRed(terrain_sampler, corner);
  float a = lerp(h.w, h.z, f.x);
  float b = lerp(h.x, h.y, f.x);
  return lerp(a, b, f.y);
}

// A normal texel by sampling at its centre, ((i + 1/2) / nx, (k + 1/2) / nz), through the point
// sampler: half a texel from its edges, so exactly texel (i, k).
float3 terrain_normal_texel(uint i, uint k) {
  float2 centre = (float2(float(i), float(k)) + 0.5) / float2(P.terrain_dims.xy);
  return normals_map.SampleLevel(terrain_sampler, centre, 0.0).xyz;
}

float3 terrain_normal(float2 p) {
  uint i0, i1, k0, k1;
  float2 f;
  terrain_texels(p, i0, i1, k0, k1, f);
  float3 a = lerp(terrain_normal_texel(i0, k0), terrain_normal_texel(i1, k0), f.x);
  float3 b = lerp(terrain_normal_texel(i0, k1), terrain_normal_texel(i1, k1), f.x);
  return normalize(lerp(a, b, f.y));
}

// Height above the contact surface, the terrain raised by half the lift terrain_eps (negative:
// in contact). Corrected particles go to terrain + terrain_eps, so the half left over absorbs the
// float rounding of a height test.
float terrain_clearance(float3 x) { return x.y - terrain_height(x.xz) - 0.5 * P.terrain_eps; }

#endif  // FLUID_TERRAIN_HLSLI
