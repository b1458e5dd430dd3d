// terrain.glsl - height and normal lookups in the terrain's maps, and the collision search of
// METHOD.md §2. Mirrors core/src/terrain.cpp (sample_height, sample_normal) and
// CpuBackend::terrain_collision step for step. Needs the Heights and Normals buffers declared
// by the including shader as `heights[]` and `normals[]`.

// Bilinear weights between texel centres, clamped to the edge: texel (i, k) has its centre at
// min + texel * (i + 1/2, k + 1/2).
void terrain_texels(vec2 p, out uint i0, out uint i1, out uint k0, out uint k1, out vec2 f) {
  uint nx = P.terrain_dims.x, nz = P.terrain_dims.y;
  vec2 u = (p - P.terrain_box.xy) * P.terrain_texel.zw - 0.5;
  u = clamp(u, vec2(0.0), vec2(float(nx - 1u), float(nz - 1u)));
  i0 = nx > 1u ? min(uint(floor(u.x)), nx - 2u) : 0u;
  k0 = nz > 1u ? min(uint(floor(u.y)), nz - 2u) : 0u;
  i1 = min(i0 + 1u, nx - 1u);
  k1 = min(k0 + 1u, nz - 1u);
  f = u - vec2(float(i0), float(k0));
}

float terrain_height(vec2 p) {
  uint i0, i1, k0, k1;
  vec2 f;
  terrain_texels(p, i0, i1, k0, k1, f);
  uint nx = P.terrain_dims.x;
  float a = mix(heights[i0 + nx * k0], heights[i1 + nx * k0], f.x);
  float b = mix(heights[i0 + nx * k1], heights[i1 + nx * k1], f.x);
  return mix(a, b, f.y);
}

vec3 terrain_normal(vec2 p) {
  uint i0, i1, k0, k1;
  vec2 f;
  terrain_texels(p, i0, i1, k0, k1, f);
  uint nx = P.terrain_dims.x;
  vec3 a = mix(normals[i0 + nx * k0].xyz, normals[i1 + nx * k0].xyz, f.x);
  vec3 b = mix(normals[i0 + nx * k1].xyz, normals[i1 + nx * k1].xyz, f.x);
  return normalize(mix(a, b, f.y));
}

// Height above the contact surface, the terrain raised by half the lift terrain_eps (negative:
// in contact). Corrected particles go to terrain + terrain_eps, so the half left over absorbs the
// float rounding of a height test: no particle the device left alone is below the terrain even
// in double precision.
float terrain_clearance(vec3 x) { return x.y - terrain_height(x.xz) - 0.5 * P.terrain_eps; }

// The ground's share of a particle's density, as the box walls' (common.glsl, wall_share): the
// map's local plane at distance d = (y - H) n_y, treated as liquid at rest density beyond it.
// Mirrors kernels::terrain_share.
float terrain_share(vec3 x, out vec3 grad) {
  vec3 n = terrain_normal(x.xz);
  float d = max(x.y - terrain_height(x.xz), 0.0) * n.y;
  grad = P.wall_scale * wall_slope(d) * n;
  return P.wall_scale * wall_fraction(d);
}
