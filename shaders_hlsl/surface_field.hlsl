// Surface, step 5: the volume fraction phi = sum_j (m / rho_0) W_poly6(x - x_j, h) at each
// corner of a marked brick (one group per brick), gathered from the 27 grid cells around the
// corner (nine rows of three, common.hlsli; the grid passes ran on the current positions).
// surface_field() in surface.cpp is its reference.
// A thread takes a row of the brick's corners along x (FLUID_BRICK of them, FLUID_BRICK^2 threads
// of the brick's group): they share y and z, and their cells' rows, so that one walk over the union of
// the rows serves the four, each candidate's position loaded once; a candidate beyond a corner's
// own three cells of a row is farther than a cell (>= h) and adds nothing.
#include "common.hlsli"
#include "surface.hlsli"
Buffer<float4> sorted : FLUID_SRV(FLUID_SLOT_SORTED);
StructuredBuffer<uint> cell_count : FLUID_SRV(FLUID_SLOT_CELL_COUNT);
Buffer<uint> cell_start : FLUID_SRV(FLUID_SLOT_CELL_START);
StructuredBuffer<uint> marked_bricks : FLUID_SRV(FLUID_SLOT_ACTIVE);
RWBuffer<float> field : FLUID_UAV(FLUID_SLOT_FIELD, 0);

[numthreads(FLUID_GROUP_BRICK_ROWS, 1, 1)]
void main(uint3 lid3 : SV_GroupThreadID, uint3 group : SV_GroupID) {
  uint slot = group.x, t = lid3.x;
  uint3 c0 = brick_coord(marked_bricks[slot]) * kBrick + uint3(0u, t % kBrick, t / kBrick);  // the row's first corner
  // The row's corners: x of each, whether inside the grid.
  float3 x0 = corner_position(c0);
  float4 xs = x0.x + S.origin.w * float4(0.0, 1.0, 2.0, 3.0);
  // Which of the four lie on the grid, by unsigned compares (c0 is never negative). With
  // corner_inside(int3(c0)) the first corner of every row read 0 under Direct3D 11 on Wine
  // (vkd3d-shader 2.1's DXBC), the other three right.
  bool row_inside = c0.y < S.corner_dims.y && c0.z < S.corner_dims.z;
  bool4 inside = bool4(row_inside && c0.x < S.corner_dims.x, row_inside && c0.x + 1u < S.corner_dims.x,
                       row_inside && c0.x + 2u < S.corner_dims.x, row_inside && c0.x + 3u < S.corner_dims.x);
  float4 sum = float4(0.0, 0.0, 0.0, 0.0);
  if (any(inside)) {
    int3 ci = cell_coord(x0);
    int x_last = cell_coord(float3(xs.w, x0.y, x0.z)).x;
    float inv_h2 = P.inv_h * P.inv_h;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy) {
        uint cfirst, clast;
        if (!neighbour_rows(ci, x_last, dy, dz, cfirst, clast)) continue;
        uint start = cell_start[cfirst], end = cell_start[clast] + cell_count[clast];
        for (uint j = start; j < end; ++j) {
          float3 xj = position_of(sorted, j);
          float4 rx = xs - xj.x;
          float ry = x0.y - xj.y, rz = x0.z - xj.z;
          float4 q2 = (rx * rx + ry * ry + rz * rz) * inv_h2;
          float4 d = 1.0 - q2;
          sum += (q2 < 1.0) ? d * d * d : float4(0.0, 0.0, 0.0, 0.0);
        }
      }
  }
  float4 phi = S.volume * P.poly6_scaled * sum;
  uint base = slot * kGroupBrick + kBrick * t;  // local_linear(0, t % 4, t / 4)
  field[base + 0u] = inside.x ? phi.x : 0.0;
  field[base + 1u] = inside.y ? phi.y : 0.0;
  field[base + 2u] = inside.z ? phi.z : 0.0;
  field[base + 3u] = inside.w ? phi.w : 0.0;
}
