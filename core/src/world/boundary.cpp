// boundary.cpp - the boundary samples of the box and the terrain (boundary.h).
#include "fluid/boundary.h"

#include "fluid/plan.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <utility>
#include <cmath>
#include <cstdint>

namespace fluid {

namespace {

struct Solid {
  const Scene& scene;
  const HeightField& terrain;
  // The liquid's space: inside the (closed) box and, with a terrain, above the map.
  bool liquid(const glm::dvec3& x) const {
    const Box& d = scene.domain;
    for (int a = 0; a < 3; ++a)
      if (x[a] < d.min[a] || x[a] > d.max[a]) return false;
    return terrain.empty() || x.y > sample_height(terrain, x.x, x.z);
  }
};

}  // namespace

BoundarySamples make_boundary_samples(const Scene& scene, const HeightField& terrain, const Grid& grid) {
  BoundarySamples out;
  out.cell_start.assign(grid.cells(), 0u);
  out.cell_count.assign(grid.cells(), 0u);
  out.cell_near.assign(grid.cells(), 0u);
  if (!scene.boundary.particles) return out;

  const double s = scene.fluid.spacing, h = scene.h();
  const glm::dvec3 lo = scene.domain.min, hi = scene.domain.max;
  const Solid solid{scene, terrain};
  const int layers = static_cast<int>(std::ceil(h / s));  // beyond a face, within h of it

  // Per axis: the seeding lattice inside the box, and `layers` layers beyond each face at half a
  // spacing and more from it (so a liquid seeded from a face continues into them).
  std::array<std::vector<double>, 3> inside, beyond;
  for (int a = 0; a < 3; ++a) {
    const auto n = static_cast<int>(std::floor((hi[a] - lo[a]) / s + 1e-9));
    for (int i = 0; i < n; ++i) inside[a].push_back(lo[a] + s * (i + 0.5));
    for (int k = 0; k < layers; ++k)
      beyond[a].push_back(lo[a] - s * (k + 0.5)), beyond[a].push_back(hi[a] + s * (k + 0.5));
  }

  // Offsets, half a spacing apart, within h: a solid point is within reach of the liquid when one
  // of them lands in the liquid's space (ordered by length, so that most tests stop early).
  std::vector<glm::dvec3> offsets;
  const int m = 2 * layers;
  for (int k = -m; k <= m; ++k)
    for (int j = -m; j <= m; ++j)
      for (int i = -m; i <= m; ++i) {
        const glm::dvec3 o = 0.5 * s * glm::dvec3(i, j, k);
        if (glm::dot(o, o) < h * h) offsets.push_back(o);
      }
  std::sort(offsets.begin(), offsets.end(),
            [](const glm::dvec3& a, const glm::dvec3& b) { return glm::dot(a, a) < glm::dot(b, b); });
  const auto within_reach = [&](const glm::dvec3& x) {
    for (const glm::dvec3& o : offsets)
      if (solid.liquid(x + o)) return true;
    return false;
  };
  const auto height = [&](double x, double z) { return sample_height(terrain, x, z); };

  // The box's walls: every point of the three axes' sets with a coordinate beyond a face, within
  // h of the box. Under a terrain that rises above the floor, the floor's layers give way to the
  // terrain's columns (below), so that nothing is counted twice.
  std::vector<glm::dvec3> box, ground;
  std::array<std::vector<std::pair<double, bool>>, 3> axis;  // coordinate, beyond a face
  for (int a = 0; a < 3; ++a) {
    for (double v : inside[a]) axis[a].push_back({v, false});
    for (double v : beyond[a]) axis[a].push_back({v, true});
  }
  for (const auto& [x, bx] : axis[0])
    for (const auto& [y, by] : axis[1])
      for (const auto& [z, bz] : axis[2]) {
        if (!bx && !by && !bz) continue;
        const glm::dvec3 p(x, y, z);
        if (glm::length(p - glm::clamp(p, lo, hi)) >= h) continue;
        if (!terrain.empty() && !within_reach(p)) continue;  // beside the walls below the terrain
        const bool floor_only = by && y < lo.y && !bx && !bz;
        if (floor_only && !terrain.empty() && height(x, z) > lo.y) continue;
        box.push_back(p);
      }

  // The terrain: per column of the lattice inside the box, samples at H - s (k + 1/2) down to h
  // below the lowest height within h + s of the column (a cliff's face included: its foot is the
  // low point beside the column), and no deeper than the floor's layers; each within reach.
  if (!terrain.empty()) {
    const int r = layers + 1;
    for (std::size_t k = 0; k < inside[2].size(); ++k)
      for (std::size_t i = 0; i < inside[0].size(); ++i) {
        const double x = inside[0][i], z = inside[2][k], top = height(x, z);
        if (!(top > lo.y)) continue;  // at or below the floor: the floor's layers
        double low = top;
        for (int dk = -r; dk <= r; ++dk)
          for (int di = -r; di <= r; ++di)
            if (di * di + dk * dk <= r * r)
              low = std::min(low, height(std::clamp(x + di * s, lo.x, hi.x), std::clamp(z + dk * s, lo.z, hi.z)));
        const double bottom = std::max(low - h - s, lo.y - s * layers);
        for (int j = 0;; ++j) {
          const double y = top - s * (j + 0.5);
          if (y < bottom) break;
          if (y >= hi.y) continue;
          const glm::dvec3 p(x, y, z);
          if (within_reach(p)) ground.push_back(p);
        }
      }
  }
  out.box = box.size();
  out.terrain = ground.size();

  // Counting sort by cell, the grid's own numbering and clamping (Grid::cell_of).
  std::vector<glm::dvec3> all = std::move(box);
  all.insert(all.end(), ground.begin(), ground.end());
  for (const glm::dvec3& x : all) ++out.cell_count[grid.cell_of(x)];
  std::uint32_t sum = 0;
  for (std::size_t c = 0; c < out.cell_count.size(); ++c) out.cell_start[c] = sum, sum += out.cell_count[c];
  out.positions.resize(all.size());
  std::vector<std::uint32_t> fill = out.cell_start;
  for (const glm::dvec3& x : all) out.positions[fill[grid.cell_of(x)]++] = x;
  // Each cell's count summed over its 3 x 3 x 3 block, clipped to the grid.
  const glm::ivec3 d(grid.dims);
  for (int z = 0; z < d.z; ++z)
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x) {
        std::uint32_t near = 0;
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const glm::ivec3 c(x + dx, y + dy, z + dz);
              if (c.x < 0 || c.y < 0 || c.z < 0 || c.x >= d.x || c.y >= d.y || c.z >= d.z) continue;
              near += out.cell_count[static_cast<std::size_t>(c.x + d.x * (c.y + d.y * c.z))];
            }
        out.cell_near[static_cast<std::size_t>(x + d.x * (y + d.y * z))] = near;
      }
  return out;
}

}  // namespace fluid
