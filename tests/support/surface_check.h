// surface_check.h - a GPU backend's surface against the CPU reference of the extraction
// (surface.cpp), and its geometry-shader route against its compute mesh; shared by the Vulkan
// and Direct3D 11 tests.
#pragma once

#include "fluid/plan.h"
#include "fluid/surface.h"
#include "test_util.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <unordered_map>
#include <vector>

namespace fluid::test {

// Float rounding of the field (sums of up to ~100 terms of order 0.01, in float): 2e-5. A corner
// this close to the iso level may fall on the other side of it on the GPU and change the mesh's
// topology there; the reference mesh is then made with the GPU's value at those corners only.
inline constexpr double kFieldTol = 2e-5;
// With anisotropic kernels a term is up to max_stretch^2 = 16 times larger, and its q comes
// from a float eigen-decomposition: measured up to 1.5e-5 on the dam break; 1e-4.
inline constexpr double kFieldTolAnisotropic = 1e-4;
inline double field_tolerance(const Scene& scene) {
  return scene.surface.anisotropic ? kFieldTolAnisotropic : kFieldTol;
}
// Vertex positions: the field's error over the field's change along the edge. That change is
// ~1 across a cell at a steep surface but can be ~1e-3 where the surface grazes an edge: the
// dam break after 400 steps (with the artificial viscosity) has a vertex 1.6e-3 cells off
// from a field error of 1.5e-6. So 3e-3 of a cell; normals within 1e-3 rad.
inline constexpr double kPositionTolCells = 3e-3;
inline constexpr double kNormalTol = 1e-3;

inline Plan surface_plan(const Scene& scene, std::uint32_t n) {
  PlanOptions o;
  o.surface = true;
  return build_plan(scene, n, o);
}

// A triangle as the edges of its vertices, rotated so that the smallest comes first (winding
// kept).
inline std::array<std::uint32_t, 3> edge_triangle(const SurfaceMesh& m, const glm::uvec3& t) {
  std::array<std::uint32_t, 3> e{m.edges[t.x], m.edges[t.y], m.edges[t.z]};
  while (e[0] > e[1] || e[0] > e[2]) std::rotate(e.begin(), e.begin() + 1, e.end());
  return e;
}

struct MeshDiff {
  bool same_topology = false;  // the same vertices (edge keys) and the same triangles
  double max_position = 0.0;   // m
  double max_normal = 0.0;     // 1 - n_ref . n_gpu
};

inline MeshDiff compare_meshes(const SurfaceMesh& ref, const SurfaceMesh& got) {
  MeshDiff d;
  REQUIRE(ref.edges.size() == ref.positions.size());
  REQUIRE(got.edges.size() == got.positions.size());
  if (ref.positions.size() != got.positions.size() || ref.triangles.size() != got.triangles.size()) return d;
  std::unordered_map<std::uint32_t, std::size_t> at;
  for (std::size_t i = 0; i < ref.edges.size(); ++i) at[ref.edges[i]] = i;
  for (std::size_t i = 0; i < got.edges.size(); ++i) {
    const auto it = at.find(got.edges[i]);
    if (it == at.end()) return d;
    d.max_position = std::max(d.max_position, glm::length(got.positions[i] - ref.positions[it->second]));
    d.max_normal = std::max(d.max_normal, 1.0 - glm::dot(got.normals[i], ref.normals[it->second]));
  }
  std::vector<std::array<std::uint32_t, 3>> a, b;
  for (const auto& t : ref.triangles) a.push_back(edge_triangle(ref, t));
  for (const auto& t : got.triangles) b.push_back(edge_triangle(got, t));
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  d.same_topology = a == b;
  return d;
}

// The mesh `dev` (a GPU backend holding `state`, with read_buffer) extracts, checked against the
// reference mesh of the same live particles; also the field of every marked brick against the
// reference field, and that no corner with a non-zero field was left unmarked.
template <class GpuBackend>
SurfaceMesh check_surface_against_reference(GpuBackend& dev, const Scene& scene, const Plan& plan, const State& state) {
  const SurfaceMesh got = dev.extract_surface();
  const std::vector<Particle> live(state.particles.begin(), state.particles.begin() + state.step.n_active);
  const SurfaceGrid& g = plan.surface_grid;
  const double tol = field_tolerance(scene);
  std::vector<double> phi = surface_field(scene, g, live);
  std::vector<std::uint32_t> slot(plan.bricks());
  std::vector<float> field(std::size_t(plan.bricks()) * FLUID_GROUP_BRICK);
  std::memcpy(slot.data(), dev.read_buffer(ResourceId::BrickSlot).data(), slot.size() * 4);
  std::memcpy(field.data(), dev.read_buffer(ResourceId::Field).data(), field.size() * 4);
  double worst = 0.0;
  std::size_t lost = 0, marked = 0, ambiguous = 0;
  for (std::size_t k = 0; k <= g.dims.z; ++k)
    for (std::size_t j = 0; j <= g.dims.y; ++j)
      for (std::size_t i = 0; i <= g.dims.x; ++i) {
        const std::size_t b =
            i / FLUID_BRICK + plan.brick_dims.x * (j / FLUID_BRICK + plan.brick_dims.y * (k / FLUID_BRICK));
        double& want = phi[g.corner_index(i, j, k)];
        if (slot[b] == FLUID_NO_SLOT) {
          lost += want != 0.0;
          continue;
        }
        const std::size_t l = i % FLUID_BRICK + FLUID_BRICK * (j % FLUID_BRICK + FLUID_BRICK * (k % FLUID_BRICK));
        const double have = field[slot[b] * FLUID_GROUP_BRICK + l];
        worst = std::max(worst, std::abs(have - want));
        // Corners within the tolerance of the iso level take the GPU's value (and side).
        if (std::abs(want - kSurfaceIso) < tol) want = have, ++ambiguous;
      }
  for (std::uint32_t s : slot) marked += s != FLUID_NO_SLOT;
  const SurfaceMesh ref = marching_cubes(g, phi, kSurfaceIso);
  INFO(ambiguous << " corners within " << tol << " of the iso level");
  INFO("marked bricks " << marked << " of " << plan.bricks() << "; field error " << worst << "; lost corners " << lost);
  CHECK(lost == 0);
  CHECK(worst < tol);
  INFO("reference: " << ref.positions.size() << " vertices, " << ref.triangles.size()
                     << " triangles; GPU: " << got.positions.size() << ", " << got.triangles.size());
  const MeshDiff d = compare_meshes(ref, got);
  INFO("max position difference " << d.max_position << " m, max normal 1 - cos " << d.max_normal);
  CHECK(d.same_topology);
  CHECK(d.max_position < kPositionTolCells * g.cell);
  CHECK(d.max_normal < kNormalTol);
  return got;
}

// The geometry-shader route's soup (3 vertices a triangle) against the compute mesh: triangle i
// of one is triangle i of the other, on the same edges; the same float arithmetic on the same
// field, so equal up to the compiler's contractions.
inline void check_soup_matches(const SurfaceMesh& soup, const SurfaceMesh& welded) {
  REQUIRE(welded.triangles.size() > 1000);
  REQUIRE(soup.triangles.size() == welded.triangles.size());
  REQUIRE(soup.positions.size() == 3 * soup.triangles.size());
  double worst_position = 0.0, worst_normal = 0.0;
  std::size_t other_edge = 0;
  for (std::size_t t = 0; t < soup.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = soup.triangles[t][k], b = welded.triangles[t][k];
      other_edge += soup.edges[a] != welded.edges[b];
      worst_position = std::max(worst_position, glm::length(soup.positions[a] - welded.positions[b]));
      worst_normal = std::max(worst_normal, glm::length(soup.normals[a] - welded.normals[b]));
    }
  INFO("max position difference " << worst_position << " m, normal " << worst_normal);
  CHECK(other_edge == 0);
  CHECK(worst_position < 1e-6);
  CHECK(worst_normal < 1e-5);
}

}  // namespace fluid::test
