// dfsph_pairs.hlsli - for_pairs(i, x_i, pairs): liquid_pair(pairs, j) for each neighbour j != i
// of particle i (the density pass's record, or for a particle with a row of more candidates than
// a mask holds the cells' candidates, some beyond h), then with FLUID_FLAG_BOUNDARY
// boundary_pair(pairs, b) for each boundary sample of the 27 cells (some beyond h), unless the pass
// defines FLUID_PAIRS_LIQUID_ONLY (its boundary share from dfsph_boundary_grad, and no
// boundary_pair). Included after the pass's Pairs, liquid_pair and boundary_pair (dfsph.hlsli).
void for_pairs(uint i, float3 xi, inout Pairs pairs) {
  int3 ci = cell_coord(xi);
  uint count = neighbour_count[i];
  if (neighbours_listed(count)) {
    NeighbourWalk walk = start_neighbours(i, ci);
    uint j;
    for (uint k = 0u; k < count && next_neighbour(neighbours, cell_start, walk, j); ++k) liquid_pair(pairs, j);
  } else {
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy) {
        uint c0, c1;
        if (!neighbour_row(ci, dy, dz, c0, c1)) continue;
        uint start = cell_start[c0], end = cell_start[c1] + cell_count[c1];
        for (uint j = start; j < end; ++j)
          if (j != i) liquid_pair(pairs, j);
      }
  }
#if !defined(FLUID_PAIRS_LIQUID_ONLY)
  if ((P.flags & FLUID_FLAG_BOUNDARY) == 0u || boundary_near[cell_linear(ci)] == 0u) return;
  for (int bz = -1; bz <= 1; ++bz)
    for (int by = -1; by <= 1; ++by) {
      uint c0, c1;
      if (!neighbour_row(ci, by, bz, c0, c1)) continue;
      uint bstart = boundary_start[c0], bend = boundary_start[c1] + boundary_count[c1];
      for (uint b = bstart; b < bend; ++b) boundary_pair(pairs, b);
    }
#endif
}
