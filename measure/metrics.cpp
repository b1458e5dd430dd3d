#include "metrics.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

namespace fluid {

DensityError density_error(const Snapshot& s, double rest_density) {
  DensityError e;
  std::size_t n = 0;
  for (double rho : s.density) {
    if (!std::isfinite(rho)) {
      e.max = std::numeric_limits<double>::infinity();
      continue;
    }
    const double r = std::abs(rho - rest_density) / rest_density;
    e.mean += r;
    e.max = std::max(e.max, r);
    ++n;
  }
  if (n) e.mean /= static_cast<double>(n);
  return e;
}

namespace {

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
glm::dvec3 closest_on_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + ab * (d1 / (d1 - d3));
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Triangles binned by the cells their bounding boxes overlap.
struct TriangleGrid {
  const SurfaceMesh& mesh;
  double cell = 0.0;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells;

  static std::int64_t key(std::int64_t i, std::int64_t j, std::int64_t k) {
    const std::int64_t o = 1 << 20;
    return ((i + o) << 42) | ((j + o) << 21) | (k + o);
  }
  glm::i64vec3 cell_of(const glm::dvec3& p) const {
    return {static_cast<std::int64_t>(std::floor(p.x / cell)), static_cast<std::int64_t>(std::floor(p.y / cell)),
            static_cast<std::int64_t>(std::floor(p.z / cell))};
  }

  explicit TriangleGrid(const SurfaceMesh& m) : mesh(m) {
    double len = 0.0;
    for (const auto& t : m.triangles) len += glm::length(m.positions[t.y] - m.positions[t.x]);
    cell = std::max(2.0 * len / static_cast<double>(std::max<std::size_t>(1, m.triangles.size())), 1e-9);
    for (std::uint32_t ti = 0; ti < m.triangles.size(); ++ti) {
      const auto& t = m.triangles[ti];
      const glm::dvec3 lo = glm::min(glm::min(m.positions[t.x], m.positions[t.y]), m.positions[t.z]);
      const glm::dvec3 hi = glm::max(glm::max(m.positions[t.x], m.positions[t.y]), m.positions[t.z]);
      const auto a = cell_of(lo), b = cell_of(hi);
      for (auto k = a.z; k <= b.z; ++k)
        for (auto j = a.y; j <= b.y; ++j)
          for (auto i = a.x; i <= b.x; ++i) cells[key(i, j, k)].push_back(ti);
    }
  }

  double distance(const glm::dvec3& p) const {
    const auto c = cell_of(p);
    double best = std::numeric_limits<double>::infinity();
    const auto visit = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
      const auto it = cells.find(key(i, j, k));
      if (it == cells.end()) return;
      for (std::uint32_t ti : it->second) {
        const auto& t = mesh.triangles[ti];
        const double d =
            glm::length(p - closest_on_triangle(p, mesh.positions[t.x], mesh.positions[t.y], mesh.positions[t.z]));
        best = std::min(best, d);
      }
    };
    // Rings of cells at Chebyshev distance r: every point of ring r + 1 is at least r cells away,
    // so once the best distance is within r cells nothing farther can beat it.
    for (std::int64_t r = 0; r < (1 << 19); ++r) {
      for (std::int64_t k = c.z - r; k <= c.z + r; ++k)
        for (std::int64_t j = c.y - r; j <= c.y + r; ++j)
          for (std::int64_t i = c.x - r; i <= c.x + r; ++i) {
            if (std::max({std::abs(i - c.x), std::abs(j - c.y), std::abs(k - c.z)}) != r) continue;
            visit(i, j, k);
          }
      if (best <= static_cast<double>(r) * cell) break;
    }
    return best;
  }
};

}  // namespace

double mean_vertex_to_mesh_distance(const SurfaceMesh& from, const SurfaceMesh& to) {
  if (from.positions.empty()) return to.triangles.empty() ? 0.0 : std::numeric_limits<double>::infinity();
  if (to.triangles.empty()) return std::numeric_limits<double>::infinity();
  const TriangleGrid grid(to);
  double sum = 0.0;
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(from.positions.size()); ++i)
    sum += grid.distance(from.positions[static_cast<std::size_t>(i)]);
  return sum / static_cast<double>(from.positions.size());
}

double surface_distance(const SurfaceMesh& a, const SurfaceMesh& b) {
  return 0.5 * (mean_vertex_to_mesh_distance(a, b) + mean_vertex_to_mesh_distance(b, a));
}

glm::dvec3 centre_of_mass(const std::vector<Particle>& ps) {
  glm::dvec3 c(0.0);
  for (const auto& p : ps) c += p.position;
  return ps.empty() ? c : c / static_cast<double>(ps.size());
}

std::optional<double> position_rms_by_id(const std::vector<Particle>& a, const std::vector<Particle>& b) {
  if (a.size() != b.size()) return std::nullopt;
  std::unordered_map<std::uint32_t, glm::dvec3> pos;
  for (const auto& p : b) pos[p.id] = p.position;
  double sum = 0.0;
  for (const auto& p : a) {
    const auto it = pos.find(p.id);
    if (it == pos.end()) return std::nullopt;
    const glm::dvec3 d = p.position - it->second;
    sum += glm::dot(d, d);
  }
  return a.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(a.size()));
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto k = static_cast<std::size_t>(
      std::clamp(std::ceil(q * static_cast<double>(v.size())) - 1.0, 0.0, static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

double free_surface_height(const std::vector<Particle>& ps, double spacing) {
  std::vector<double> y;
  y.reserve(ps.size());
  for (const auto& p : ps) y.push_back(p.position.y);
  return quantile(std::move(y), 0.99) + 0.5 * spacing;
}

double surge_front(const std::vector<Particle>& ps, const Scene& scene) {
  std::vector<double> x;
  const double floor_band = scene.domain.min.y + 2.0 * scene.h();
  for (const auto& p : ps)
    if (p.position.y < floor_band) x.push_back(p.position.x);
  return quantile(std::move(x), 0.995) + 0.5 * scene.fluid.spacing;
}

}  // namespace fluid
