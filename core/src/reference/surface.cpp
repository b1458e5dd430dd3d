// surface.cpp - volume-fraction field, marching cubes and the mesh writers.
#include "fluid/surface.h"

#include "fluid/atomic_file.h"

#include "fluid/kernels.h"
#include "io/little_endian.h"
#include "mc_tables.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <system_error>
#include <unordered_map>

namespace fluid {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxCorners = std::size_t(1) << 27;  // 1 GiB of doubles
constexpr double kMinT = kSurfaceMinT;

bool finite3(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Central differences of the corner values, one-sided on the grid's border; per unit length.
glm::dvec3 corner_gradient(const SurfaceGrid& g, const std::vector<double>& v, std::size_t i, std::size_t j,
                           std::size_t k) {
  const std::size_t c[3] = {i, j, k};
  glm::dvec3 grad(0.0);
  for (int a = 0; a < 3; ++a) {
    std::size_t lo[3] = {i, j, k}, hi[3] = {i, j, k};
    if (c[a] > 0) --lo[a];
    if (c[a] < g.dims[a]) ++hi[a];
    const double span = double(hi[a] - lo[a]) * g.cell;
    if (span > 0.0) grad[a] = (v[g.corner_index(hi[0], hi[1], hi[2])] - v[g.corner_index(lo[0], lo[1], lo[2])]) / span;
  }
  return grad;
}

// Marching cubes over the cells that for_each_cell(visit) hands to visit(i, j, k).
template <class ForEachCell>
SurfaceMesh march(const SurfaceGrid& g, const std::vector<double>& v, double iso, ForEachCell&& for_each_cell) {
  if (v.size() != g.corners())
    throw std::invalid_argument("marching_cubes: " + std::to_string(v.size()) + " corner values for a grid of " +
                                std::to_string(g.corners()) + " corners");
  SurfaceMesh mesh;
  std::unordered_map<std::uint64_t, std::uint32_t> vertex_of;  // key: 3 * lower corner + axis

  const auto edge_vertex = [&](std::size_t i, std::size_t j, std::size_t k, int e) -> std::uint32_t {
    const int* a = mc::kCorner[mc::kEdgeCorners[e][0]];
    const int* b = mc::kCorner[mc::kEdgeCorners[e][1]];
    const int* lo = (a[0] + a[1] + a[2] < b[0] + b[1] + b[2]) ? a : b;
    const int axis = a[0] != b[0] ? 0 : (a[1] != b[1] ? 1 : 2);
    const std::size_t li = i + std::size_t(lo[0]), lj = j + std::size_t(lo[1]), lk = k + std::size_t(lo[2]);
    const std::size_t ui = li + (axis == 0), uj = lj + (axis == 1), uk = lk + (axis == 2);
    const std::size_t lc = g.corner_index(li, lj, lk);
    const std::uint64_t key = 3u * std::uint64_t(lc) + std::uint64_t(axis);
    const auto [it, fresh] = vertex_of.try_emplace(key, std::uint32_t(mesh.positions.size()));
    if (!fresh) return it->second;
    const double v0 = v[lc], v1 = v[g.corner_index(ui, uj, uk)];
    const double t = std::clamp((iso - v0) / (v1 - v0), kMinT, 1.0 - kMinT);
    const glm::dvec3 p0 = g.corner_position(li, lj, lk), p1 = g.corner_position(ui, uj, uk);
    mesh.positions.push_back(p0 + t * (p1 - p0));
    mesh.edges.push_back(static_cast<std::uint32_t>(key));
    const glm::dvec3 grad = (1.0 - t) * corner_gradient(g, v, li, lj, lk) + t * corner_gradient(g, v, ui, uj, uk);
    const double len = glm::length(grad);
    mesh.normals.push_back(len > 0.0 && std::isfinite(len) ? -grad / len : glm::dvec3(0.0));
    return it->second;
  };

  for_each_cell([&](std::size_t i, std::size_t j, std::size_t k) {
    unsigned cube = 0;
    for (int c = 0; c < 8; ++c) {
      const double x = v[g.corner_index(i + std::size_t(mc::kCorner[c][0]), j + std::size_t(mc::kCorner[c][1]),
                                        k + std::size_t(mc::kCorner[c][2]))];
      if (x < iso) cube |= 1u << c;
    }
    if (mc::kEdgeTable[cube] == 0) return;
    std::uint32_t vert[12];
    for (int e = 0; e < 12; ++e)
      if (mc::kEdgeTable[cube] & (1u << e)) vert[e] = edge_vertex(i, j, k, e);
    // The table winds counter-clockwise seen from the below-iso side: out of the liquid.
    const std::int8_t* tri = mc::kTriTable[cube];
    for (int n = 0; tri[n] >= 0; n += 3) mesh.triangles.emplace_back(vert[tri[n]], vert[tri[n + 1]], vert[tri[n + 2]]);
  });

  fill_flat_normals(mesh);
  return mesh;
}

// ---- writers ------------------------------------------------------------------------------------

void append_number(std::string& out, double x) {
  char buf[64];
  out.append(buf, std::to_chars(buf, buf + sizeof buf, x).ptr);
}

void append_number(std::string& out, std::uint64_t x) {
  char buf[32];
  out.append(buf, std::to_chars(buf, buf + sizeof buf, x).ptr);
}

void check_mesh(const std::string& what, const SurfaceMesh& m) {
  if (m.normals.size() != m.positions.size())
    throw std::invalid_argument(what + ": " + std::to_string(m.normals.size()) + " normals for " +
                                std::to_string(m.positions.size()) + " vertices");
  for (const glm::uvec3& t : m.triangles)
    for (int c = 0; c < 3; ++c)
      if (t[c] >= m.positions.size())
        throw std::invalid_argument(what + ": a triangle refers to vertex " + std::to_string(t[c]) + " of " +
                                    std::to_string(m.positions.size()));
}

}  // namespace

void fill_flat_normals(SurfaceMesh& mesh) {
  std::vector<std::uint32_t> flat;
  for (std::size_t i = 0; i < mesh.normals.size(); ++i)
    if (mesh.normals[i] == glm::dvec3(0.0)) flat.push_back(static_cast<std::uint32_t>(i));
  if (flat.empty()) return;
  std::vector<glm::dvec3> acc(mesh.positions.size(), glm::dvec3(0.0));
  for (const glm::uvec3& t : mesh.triangles) {
    const glm::dvec3 n =
        glm::cross(mesh.positions[t.y] - mesh.positions[t.x], mesh.positions[t.z] - mesh.positions[t.x]);
    for (int c = 0; c < 3; ++c) acc[t[c]] += n;
  }
  for (std::uint32_t id : flat) {
    const double len = glm::length(acc[id]);
    if (len > 0.0) mesh.normals[id] = acc[id] / len;
  }
}

SurfaceGrid make_surface_grid(const Scene& scene, double cell_ratio) {
  if (!(cell_ratio > 0.0) || !std::isfinite(cell_ratio))
    throw std::invalid_argument("make_surface_grid: cell_ratio must be positive, got " + std::to_string(cell_ratio));
  SurfaceGrid g;
  const double h = scene.h();
  g.cell = cell_ratio * scene.fluid.spacing;
  g.origin = scene.domain.min - glm::dvec3(h);
  const glm::dvec3 extent = scene.domain.max - scene.domain.min + glm::dvec3(2.0 * h);
  double corners = 1.0;
  for (int a = 0; a < 3; ++a) {
    g.dims[a] = static_cast<unsigned>(std::max(1.0, std::ceil(extent[a] / g.cell - 1e-9)));
    corners *= double(g.dims[a]) + 1.0;
  }
  if (!(corners <= double(kMaxCorners)))
    throw std::invalid_argument("make_surface_grid: " + std::to_string(corners) + " corners at cell " +
                                std::to_string(g.cell) + " m exceed the limit of " + std::to_string(kMaxCorners) +
                                "; raise cell_ratio");
  return g;
}

std::vector<double> surface_field(const Scene& scene, const SurfaceGrid& g, const std::vector<Particle>& particles) {
  std::vector<double> phi(g.corners(), 0.0);
  const double h = scene.h(), h2 = h * h;
  const double volume = scene.particle_volume();
  for (const Particle& p : particles) {
    if (!finite3(p.position)) continue;
    std::size_t lo[3], hi[3];
    bool outside = false;
    for (int a = 0; a < 3; ++a) {
      const double l = std::ceil((p.position[a] - h - g.origin[a]) / g.cell);
      const double u = std::floor((p.position[a] + h - g.origin[a]) / g.cell);
      if (u < 0.0 || l > double(g.dims[a]) || l > u) outside = true;
      lo[a] = std::size_t(std::max(l, 0.0));
      hi[a] = std::size_t(std::min(u, double(g.dims[a])));
    }
    if (outside) continue;
    for (std::size_t k = lo[2]; k <= hi[2]; ++k)
      for (std::size_t j = lo[1]; j <= hi[1]; ++j)
        for (std::size_t i = lo[0]; i <= hi[0]; ++i) {
          const glm::dvec3 d = g.corner_position(i, j, k) - p.position;
          const double r2 = glm::dot(d, d);
          if (r2 < h2) phi[g.corner_index(i, j, k)] += volume * kernels::poly6(r2, h);
        }
  }
  return phi;
}

SurfaceMesh marching_cubes(const SurfaceGrid& g, const std::vector<double>& corner_values, double iso) {
  return march(g, corner_values, iso, [&](auto&& visit) {
    for (std::size_t k = 0; k < g.dims.z; ++k)
      for (std::size_t j = 0; j < g.dims.y; ++j)
        for (std::size_t i = 0; i < g.dims.x; ++i) visit(i, j, k);
  });
}

SurfaceMesh extract_surface(const Scene& scene, const std::vector<Particle>& particles, double cell_ratio) {
  const SurfaceGrid g = make_surface_grid(scene, cell_ratio);
  const std::vector<double> phi = surface_field(scene, g, particles);
  // Only cells with an inside corner can be crossed: the cells around the corners at or above
  // the iso level, in grid order (so the mesh is the same as marching_cubes'). One pass over the
  // corners finds them; the marching itself then follows the liquid.
  std::vector<std::uint64_t> cells;
  const std::size_t nx = g.dims.x + 1, ny = g.dims.y + 1;
  for (std::size_t c = 0; c < phi.size(); ++c) {
    if (!(phi[c] >= kSurfaceIso)) continue;
    const std::size_t i = c % nx, j = (c / nx) % ny, k = c / (nx * ny);
    for (std::size_t dk = 0; dk < 2; ++dk)
      for (std::size_t dj = 0; dj < 2; ++dj)
        for (std::size_t di = 0; di < 2; ++di) {
          if (i < di || j < dj || k < dk) continue;
          const std::size_t ci = i - di, cj = j - dj, ck = k - dk;
          if (ci >= g.dims.x || cj >= g.dims.y || ck >= g.dims.z) continue;
          cells.push_back(ci + std::uint64_t(g.dims.x) * (cj + std::uint64_t(g.dims.y) * ck));
        }
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  return march(g, phi, kSurfaceIso, [&](auto&& visit) {
    for (std::uint64_t c : cells)
      visit(c % g.dims.x, (c / g.dims.x) % g.dims.y, c / (std::uint64_t(g.dims.x) * g.dims.y));
  });
}

void write_obj(const std::string& path, const SurfaceMesh& m) {
  check_mesh("write_obj " + path, m);
  std::string out = "# fluid surface mesh\n";
  const auto put3 = [&](const char* tag, const glm::dvec3& x) {
    out += tag;
    for (int a = 0; a < 3; ++a) {
      out += ' ';
      append_number(out, x[a]);
    }
    out += '\n';
  };
  for (const glm::dvec3& p : m.positions) put3("v", p);
  for (const glm::dvec3& n : m.normals) put3("vn", n);
  for (const glm::uvec3& t : m.triangles) {
    out += 'f';
    for (int c = 0; c < 3; ++c) {  // OBJ indices are 1-based
      out += ' ';
      append_number(out, std::uint64_t(t[c]) + 1);
      out += "//";
      append_number(out, std::uint64_t(t[c]) + 1);
    }
    out += '\n';
  }
  write_file_atomically(path, out);
}

void write_mesh_ply(const std::string& path, const SurfaceMesh& m) {
  static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559, "PLY floats are IEEE-754 binary32");
  check_mesh("write_mesh_ply " + path, m);
  std::string out = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(m.positions.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
                    "property float nz\nelement face " +
                    std::to_string(m.triangles.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  out.reserve(out.size() + m.positions.size() * 24 + m.triangles.size() * 13);
  for (std::size_t i = 0; i < m.positions.size(); ++i)
    for (const glm::dvec3* x : {&m.positions[i], &m.normals[i]})
      for (int a = 0; a < 3; ++a) le::append_f32(out, static_cast<float>((*x)[a]));
  for (const glm::uvec3& t : m.triangles) {
    out.push_back(3);
    for (int c = 0; c < 3; ++c) le::append32(out, t[c]);
  }
  write_file_atomically(path, out);
}

}  // namespace fluid
