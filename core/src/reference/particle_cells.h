// particle_cells.h - the particles bucketed by cubic cells of one size, so that those within that
// size of a point are found in the 27 cells around its own; and a union-find over indices. The
// reference's neighbourhood queries outside the step's grid (the anisotropic kernels of
// surface.cpp, the particle clusters of outputs.cpp) and the mesh's components share them.
#pragma once

#include "fluid/state.h"

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace fluid {

class ParticleCells {
 public:
  // Finite particles within a million cells of the origin are held (beyond, a cell index would
  // not fit its 21 bits); the others are left out.
  ParticleCells(const std::vector<Particle>& ps, double cell) : ps_(ps), cell_(cell) {
    for (std::uint32_t i = 0; i < ps.size(); ++i)
      if (holdable(ps[i].position)) cells_[key(cell_of(ps[i].position))].push_back(i), ++held_;
  }
  std::size_t held() const { return held_; }
  bool holds(std::uint32_t i) const { return holdable(ps_[i].position); }

  // f(j) for each held particle j of the 27 cells around x's (a held position), cell by cell
  // (z, y, x ascending), each cell's in index order.
  template <class F>
  void for_near(const glm::dvec3& x, F&& f) const {
    const glm::ivec3 c = cell_of(x);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(key(c + glm::ivec3(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (std::uint32_t j : it->second) f(j);
        }
  }

 private:
  bool holdable(const glm::dvec3& x) const {
    for (int a = 0; a < 3; ++a)
      if (!(std::abs(x[a] / cell_) < 1e6)) return false;  // also NaN
    return true;
  }
  glm::ivec3 cell_of(const glm::dvec3& x) const { return glm::ivec3(glm::floor(x / cell_)); }
  static std::uint64_t key(const glm::ivec3& c) {
    return (std::uint64_t(std::uint32_t(c.x) & 0x1FFFFFu) << 42) |
           (std::uint64_t(std::uint32_t(c.y) & 0x1FFFFFu) << 21) | std::uint64_t(std::uint32_t(c.z) & 0x1FFFFFu);
  }

  const std::vector<Particle>& ps_;
  double cell_;
  std::size_t held_ = 0;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

// Union-find over 0 .. n - 1; a set's root is its smallest index.
struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) {
    for (std::uint32_t i = 0; i < n; ++i) parent[i] = i;
  }
  std::uint32_t find(std::uint32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(std::uint32_t a, std::uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[a < b ? b : a] = a < b ? a : b;
  }
};

}  // namespace fluid
