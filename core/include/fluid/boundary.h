// boundary.h - the solid boundaries as boundary particles (scene.h, BoundaryParams).
//
// The solid within reach of the liquid (closer than h to some point of the liquid's space: inside
// the box and above the terrain) is sampled once, at set-up, at the particle spacing s, so that a
// liquid seeded against a boundary continues into its samples:
//   * beyond each face of the box, ceil(h / s) layers at s/2, 3s/2, ... from it, on the seeding
//     lattice (domain.min + s (i + 1/2)) along the face; edges and corners likewise;
//   * under the height map, per lattice column (x, z) inside the box, samples at H(x, z) - s/2,
//     H - 3s/2, ... down to h below the lowest height within h + s of the column, so that a
//     cliff, a curb or a pit wall beside a column is sampled down to its foot.
// Where the map rises above the floor its columns replace the floor's layers, so nothing is
// counted twice. Each sample is a particle of the liquid's mass frozen in place (Adami et al.
// 2012): it adds m W(x_i - x_b) to a liquid particle's density and pushes it with the pressure
// interpolated to it (the boundary_pressure pass). The samples are sorted by the cell of the
// plan's grid (the liquid's), clamped into the grid like a particle's, so that a pass finds them
// through the same 27 cells as its neighbours.
#pragma once

#include "fluid/scene.h"
#include "fluid/terrain.h"

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace fluid {

struct Grid;

struct BoundarySamples {
  std::vector<glm::dvec3> positions;      // sorted by cell
  std::vector<std::uint32_t> cell_start;  // per grid cell: the first of its samples
  std::vector<std::uint32_t> cell_count;  // per grid cell: how many
  // Per grid cell: the samples in it and its 26 neighbour cells, the ones a particle in the cell
  // may have within h. 0 lets the GPU passes skip the boundary rows of such a particle (most of
  // the liquid's inside), where they would find nothing.
  std::vector<std::uint32_t> cell_near;
  std::size_t box = 0;      // the box walls' samples
  std::size_t terrain = 0;  // the height map's
  bool empty() const { return positions.empty(); }
};

// The samples of a scene's box and terrain (an empty map: the box only); none when
// scene.boundary.particles is false. `grid` is the plan's (make_grid).
BoundarySamples make_boundary_samples(const Scene& scene, const HeightField& terrain, const Grid& grid);

}  // namespace fluid
