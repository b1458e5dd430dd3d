// Surface, step 5: the volume fraction phi = sum_j (m / rho_0) W_poly6(x - x_j, h) at each
// corner of a marked brick (one group per brick), gathered from the 27 grid cells around the
// corner (nine rows of three, common.hlsli; the grid passes ran on the current positions).
// surface_field() in surface.cpp is its reference.
// A thread takes two rows of the brick's corners along x, at y and y + 1 (2 FLUID_BRICK corners,
// FLUID_BRICK^2 / 2 threads a brick): they share z and most of their cells' rows, so that one walk
// over the union of the rows serves the eight, each candidate's position loaded once; a candidate
// beyond a corner's own three cells of a row, or its own three rows, is farther than a cell
// (>= h) and adds nothing. (On lavapipe fewer, fuller invocations cost less: docs/results.md.)
// With FLUID_ANISOTROPIC each candidate's term is its anisotropic kernel's (surface_anisotropy.hlsl):
// a_j W_poly6 at q = (x - c_j)^T G_j (x - c_j). Along a row, x = x0 + k s e_x, q is a quadratic in
// k: q(k) = q(0) + 2 k s (G d)_x + k^2 s^2 G_xx, d = x0 - c_j, and the second row's is the first's
// moved by s e_y; the kernel lies within h of the particle, so the walk above serves it unchanged.
#include "common.hlsli"
#include "surface.hlsli"
Buffer<float4> sorted : FLUID_SRV(FLUID_SLOT_SORTED);
StructuredBuffer<uint> cell_count : FLUID_SRV(FLUID_SLOT_CELL_COUNT);
Buffer<uint> cell_start : FLUID_SRV(FLUID_SLOT_CELL_START);
StructuredBuffer<uint> marked_bricks : FLUID_SRV(FLUID_SLOT_ACTIVE);
RWBuffer<float> field : FLUID_UAV(FLUID_SLOT_FIELD, 0);
#ifdef FLUID_ANISOTROPIC
Buffer<float4> aniso_centre : FLUID_SRV(FLUID_SLOT_ANISO_CENTRE);
Buffer<float4> aniso_shape : FLUID_SRV(FLUID_SLOT_ANISO_SHAPE);
#endif

[numthreads(FLUID_GROUP_BRICK_PAIRS, 1, 1)]
void main(uint3 lid3 : SV_GroupThreadID, uint3 group : SV_GroupID) {
  uint slot = group.x, t = lid3.x;
  // Two rows of the brick's corners along x a thread, at y and y + 1: eight corners.
  uint3 c0 = brick_coord(marked_bricks[slot]) * kBrick + uint3(0u, 2u * (t % 2u), t / 2u);  // the first row's first corner
  float3 x0 = corner_position(c0);
  float4 xs = x0.x + S.origin.w * float4(0.0, 1.0, 2.0, 3.0);
  float y1 = x0.y + S.origin.w;  // the second row's y
  // Which of the eight lie on the grid, by unsigned compares (c0 is never negative). With
  // corner_inside(int3(c0)) the first corner of every row read 0 under Direct3D 11 on Wine
  // (vkd3d-shader 2.1's DXBC), the other three right.
  bool4 on_x = bool4(c0.x < S.corner_dims.x, c0.x + 1u < S.corner_dims.x, c0.x + 2u < S.corner_dims.x,
                     c0.x + 3u < S.corner_dims.x);
  bool z_on = c0.z < S.corner_dims.z;
  bool row0 = z_on && c0.y < S.corner_dims.y, row1 = z_on && c0.y + 1u < S.corner_dims.y;
  bool4 inside0 = bool4(row0 && on_x.x, row0 && on_x.y, row0 && on_x.z, row0 && on_x.w);
  bool4 inside1 = bool4(row1 && on_x.x, row1 && on_x.y, row1 && on_x.z, row1 && on_x.w);
  float4 sum0 = float4(0.0, 0.0, 0.0, 0.0), sum1 = float4(0.0, 0.0, 0.0, 0.0);
  if (any(inside0) || any(inside1)) {
    int3 ci = cell_coord(x0);
    int x_last = cell_coord(float3(xs.w, x0.y, x0.z)).x;
    // The rows of cells of both corner rows: the first's three, and one more where the second
    // lies in the next cell up (a candidate in a row beyond a corner's own three is >= h away
    // and adds nothing, so each corner sums the same terms in the same order as alone).
    int dy_last = cell_coord(float3(x0.x, y1, x0.z)).y - ci.y + 1;
    float inv_h2 = P.inv_h * P.inv_h;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= dy_last; ++dy) {
        uint cfirst, clast;
        if (!neighbour_rows(ci, x_last, dy, dz, cfirst, clast)) continue;
        uint start = cell_start[cfirst], end = cell_start[clast] + cell_count[clast];
        for (uint j = start; j < end; ++j) {
#ifdef FLUID_ANISOTROPIC
          float4 c = aniso_centre[j], g0 = aniso_shape[2u * j], g1 = aniso_shape[2u * j + 1u];
          float3 d = x0 - c.xyz;
          float3 gd = float3(g0.x * d.x + g0.w * d.y + g1.x * d.z, g0.w * d.x + g0.y * d.y + g1.y * d.z,
                             g1.x * d.x + g1.y * d.y + g0.z * d.z);
          float s = S.origin.w, gxx = s * s * g0.x;
          float q00 = dot(d, gd), q10 = q00 + 2.0 * s * gd.y + s * s * g0.y;
          float4 k = float4(0.0, 1.0, 2.0, 3.0), k2 = k * k;
          float4 q0 = q00 + k * (2.0 * s * gd.x) + k2 * gxx;
          float4 q1 = q10 + k * (2.0 * s * (gd.x + s * g0.w)) + k2 * gxx;
          float4 d0 = 1.0 - q0, d1 = 1.0 - q1;
          sum0 += (q0 < 1.0) ? c.w * d0 * d0 * d0 : float4(0.0, 0.0, 0.0, 0.0);
          sum1 += (q1 < 1.0) ? c.w * d1 * d1 * d1 : float4(0.0, 0.0, 0.0, 0.0);
#else
          float3 xj = position_of(sorted, j);
          float4 rx = xs - xj.x, rx2 = rx * rx;
          float rz = x0.z - xj.z, ry0 = x0.y - xj.y, ry1 = y1 - xj.y;
          float4 q0 = (rx2 + ry0 * ry0 + rz * rz) * inv_h2, q1 = (rx2 + ry1 * ry1 + rz * rz) * inv_h2;
          float4 d0 = 1.0 - q0, d1 = 1.0 - q1;
          sum0 += (q0 < 1.0) ? d0 * d0 * d0 : float4(0.0, 0.0, 0.0, 0.0);
          sum1 += (q1 < 1.0) ? d1 * d1 * d1 : float4(0.0, 0.0, 0.0, 0.0);
#endif
        }
      }
  }
  float4 phi0 = S.volume * P.poly6_scaled * sum0, phi1 = S.volume * P.poly6_scaled * sum1;
  uint base = slot * kGroupBrick + kBrick * (2u * (t % 2u) + kBrick * (t / 2u));  // local_linear(0, y, z)
  field[base + 0u] = inside0.x ? phi0.x : 0.0;
  field[base + 1u] = inside0.y ? phi0.y : 0.0;
  field[base + 2u] = inside0.z ? phi0.z : 0.0;
  field[base + 3u] = inside0.w ? phi0.w : 0.0;
  field[base + kBrick + 0u] = inside1.x ? phi1.x : 0.0;
  field[base + kBrick + 1u] = inside1.y ? phi1.y : 0.0;
  field[base + kBrick + 2u] = inside1.z ? phi1.z : 0.0;
  field[base + kBrick + 3u] = inside1.w ? phi1.w : 0.0;
}
