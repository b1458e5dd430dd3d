// mesh_util.h - checks of surface meshes shared by the CPU and GPU surface tests.
#pragma once

#include "fluid/surface.h"
#include "test_util.h"

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

namespace fluid::test {

struct MeshStats {
  double volume = 0.0;  // divergence theorem: sum over triangles of a . (b x c) / 6
  double area = 0.0;
  double min_area = INFINITY;
  std::size_t edges = 0;
  std::size_t open_edges = 0;    // undirected edges of one triangle
  std::size_t excess_edges = 0;  // undirected edges of three or more triangles
  std::size_t flipped = 0;       // directed edges used twice: neighbours wound oppositely
  std::vector<std::pair<std::uint32_t, std::uint32_t>> open;
  bool closed() const { return open_edges == 0 && excess_edges == 0 && flipped == 0; }
};

inline MeshStats mesh_stats(const SurfaceMesh& m) {
  MeshStats s;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed, undirected;
  for (const glm::uvec3& t : m.triangles) {
    const glm::dvec3 a = m.positions[t.x], b = m.positions[t.y], c = m.positions[t.z];
    s.volume += glm::dot(a, glm::cross(b, c)) / 6.0;
    const double area = 0.5 * glm::length(glm::cross(b - a, c - a));
    s.area += area;
    s.min_area = std::min(s.min_area, area);
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t u = t[e], v = t[(e + 1) % 3];
      ++directed[{u, v}];
      ++undirected[{std::min(u, v), std::max(u, v)}];
    }
  }
  for (const auto& [e, n] : directed) s.flipped += n > 1;
  for (const auto& [e, n] : undirected) {
    ++s.edges;
    if (n == 1) {
      ++s.open_edges;
      s.open.push_back(e);
    }
    s.excess_edges += n > 2;
  }
  return s;
}

inline Scene ball_scene() {
  Scene s = unit_box_scene();
  s.fluid.spacing = 0.02;  // h = 0.04, cell 0.014
  s.domain = {{0.0, 0.0, 0.0}, {0.6, 0.6, 0.6}};
  s.blocks = {{{0.2, 0.2, 0.2}, {0.4, 0.4, 0.4}}};
  validate_scene(s);
  return s;
}

// Lattice points within r of c, one at c.
inline std::vector<Particle> ball(glm::dvec3 c, double r, double spacing) {
  std::vector<glm::dvec3> xs;
  const int n = int(std::ceil(r / spacing));
  for (int k = -n; k <= n; ++k)
    for (int j = -n; j <= n; ++j)
      for (int i = -n; i <= n; ++i) {
        const glm::dvec3 d = spacing * glm::dvec3(i, j, k);
        if (glm::length(d) <= r) xs.push_back(c + d);
      }
  return with_ids(xs);
}

}  // namespace fluid::test
