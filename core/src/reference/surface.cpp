// surface.cpp - volume-fraction field, marching cubes and the mesh writers.
#include "fluid/surface.h"

#include "fluid/atomic_file.h"

#include "fluid/interop.h"
#include "fluid/kernels.h"
#include "io/little_endian.h"
#include "mc_tables.h"
#include "particle_cells.h"

#include <glm/common.hpp>
#include <glm/exponential.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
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
  if (!(corners <= double(kMaxCorners))) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "the surface grid would have %.0f corners (%u x %u x %u cells of cell_ratio x fluid.spacing = "
                  "%.4g m over the domain), over the limit of %llu; raise surface.cell_ratio (at most 4) or "
                  "fluid.spacing, or shrink the domain",
                  corners, g.dims.x, g.dims.y, g.dims.z, g.cell, static_cast<unsigned long long>(kMaxCorners));
    throw std::invalid_argument(buf);
  }
  return g;
}

namespace {

// One Jacobi rotation of the pair (p, q) with r the third index, zeroing a_pq (Numerical
// Recipes' form), and the eigenvectors' columns p and q: surface_anisotropy.hlsl's
// jacobi_rotate in double.
void jacobi_rotate(double& app, double& aqq, double& apq, double& arp, double& arq, glm::dvec3& vp, glm::dvec3& vq) {
  if (apq == 0.0) return;
  const double theta = std::clamp((aqq - app) / (2.0 * apq), -1e15, 1e15);
  const double t = (theta >= 0.0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
  const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
  app -= t * apq;
  aqq += t * apq;
  apq = 0.0;
  const double rp = arp, rq = arq;
  arp = c * rp - s * rq;
  arq = s * rp + c * rq;
  const glm::dvec3 p0 = vp, q0 = vq;
  vp = c * p0 - s * q0;
  vq = s * p0 + c * q0;
}

}  // namespace

AnisotropicKernel anisotropic_kernel(const Scene& scene, const glm::dvec3& x, double w_others, const glm::dvec3& mean,
                                     const double covariance[6]) {
  const double h = scene.h();
  // C / h^2, diagonalised by FLUID_JACOBI_SWEEPS sweeps of the pairs (0, 1), (0, 2), (1, 2).
  double axx = covariance[0] / (h * h), ayy = covariance[1] / (h * h), azz = covariance[2] / (h * h);
  double axy = covariance[3] / (h * h), axz = covariance[4] / (h * h), ayz = covariance[5] / (h * h);
  glm::dvec3 v0(1.0, 0.0, 0.0), v1(0.0, 1.0, 0.0), v2(0.0, 0.0, 1.0);  // the eigenvectors
  for (unsigned sweep = 0; sweep < FLUID_JACOBI_SWEEPS; ++sweep) {
    jacobi_rotate(axx, ayy, axy, axz, ayz, v0, v1);
    jacobi_rotate(axx, azz, axz, axy, ayz, v0, v2);
    jacobi_rotate(ayy, azz, ayz, axy, axz, v1, v2);
  }
  const glm::dvec3 values(axx, ayy, azz);
  const double top = std::max({values.x, values.y, values.z});
  const double kr = scene.surface.max_stretch;
  glm::dvec3 ratio(1.0);
  if (top > 1e-12) ratio = glm::sqrt(glm::max(values, glm::dvec3(top / (kr * kr))) / top);
  const double b =
      std::clamp((w_others - FLUID_ANISO_WEIGHT_LO) / (FLUID_ANISO_WEIGHT_HI - FLUID_ANISO_WEIGHT_LO), 0.0, 1.0);
  AnisotropicKernel K;
  const glm::dvec3 shift = scene.surface.centre_smoothing * b * (mean - x);
  K.centre = x + shift;
  const double R = h - glm::length(shift);
  const glm::dvec3 r = R * (1.0 + b * (ratio - 1.0));
  K.amplitude = (h / r.x) * (h / r.y) * (h / r.z);
  const glm::dvec3 inv = 1.0 / (r * r);
  const glm::dvec3 e0 = v0 * inv.x, e1 = v1 * inv.y, e2 = v2 * inv.z;
  K.shape[0] = v0.x * e0.x + v1.x * e1.x + v2.x * e2.x;
  K.shape[1] = v0.y * e0.y + v1.y * e1.y + v2.y * e2.y;
  K.shape[2] = v0.z * e0.z + v1.z * e1.z + v2.z * e2.z;
  K.shape[3] = v0.x * e0.y + v1.x * e1.y + v2.x * e2.y;
  K.shape[4] = v0.x * e0.z + v1.x * e1.z + v2.x * e2.z;
  K.shape[5] = v0.y * e0.z + v1.y * e1.z + v2.y * e2.z;
  return K;
}

std::vector<AnisotropicKernel> anisotropic_kernels(const Scene& scene, const std::vector<Particle>& particles) {
  const double h = scene.h(), h2 = h * h;
  // The particles by cell of h: every neighbour within h is in the 27 cells around one's own.
  const ParticleCells cells(particles, h);
  std::vector<AnisotropicKernel> out(particles.size());
  for (std::uint32_t i = 0; i < particles.size(); ++i) {
    const glm::dvec3 x = particles[i].position;
    AnisotropicKernel& K = out[i];
    K.centre = x;
    K.shape[0] = K.shape[1] = K.shape[2] = 1.0 / h2;
    if (!cells.holds(i)) continue;
    // Sums of w, w d and w d d^T over d = x_j - x (the shader's, in metres here).
    double w_sum = 0.0;
    glm::dvec3 m(0.0);
    double c[6] = {0, 0, 0, 0, 0, 0};
    cells.for_near(x, [&](std::uint32_t j) {
      const glm::dvec3 d = particles[j].position - x;
      const double q2 = glm::dot(d, d) / h2;
      if (q2 >= 1.0) return;
      const double w = 1.0 - q2 * std::sqrt(q2);
      w_sum += w;
      m += w * d;
      c[0] += w * d.x * d.x, c[1] += w * d.y * d.y, c[2] += w * d.z * d.z;
      c[3] += w * d.x * d.y, c[4] += w * d.x * d.z, c[5] += w * d.y * d.z;
    });
    m /= w_sum;  // itself is among them: w_sum >= 1
    const double cov[6] = {c[0] / w_sum - m.x * m.x, c[1] / w_sum - m.y * m.y, c[2] / w_sum - m.z * m.z,
                           c[3] / w_sum - m.x * m.y, c[4] / w_sum - m.x * m.z, c[5] / w_sum - m.y * m.z};
    K = anisotropic_kernel(scene, x, w_sum - 1.0, x + m, cov);
  }
  return out;
}

std::vector<double> surface_field(const Scene& scene, const SurfaceGrid& g, const std::vector<Particle>& particles) {
  std::vector<double> phi(g.corners(), 0.0);
  const double h = scene.h(), h2 = h * h;
  const double volume = scene.particle_volume();
  const bool aniso = scene.surface.anisotropic;
  const std::vector<AnisotropicKernel> kernels =
      aniso ? anisotropic_kernels(scene, particles) : std::vector<AnisotropicKernel>{};
  for (std::size_t n = 0; n < particles.size(); ++n) {
    const Particle& p = particles[n];
    if (!finite3(p.position)) continue;
    std::size_t lo[3], hi[3];
    bool outside = false;
    for (int a = 0; a < 3; ++a) {
      const double l = std::ceil((p.position[a] - h - g.origin[a]) / g.cell);
      const double u = std::floor((p.position[a] + h - g.origin[a]) / g.cell);
      if (u < 0.0 || l > double(g.dims[a]) || l > u) {
        outside = true;  // (and no cast: u may be negative)
        break;
      }
      lo[a] = std::size_t(std::max(l, 0.0));
      hi[a] = std::size_t(std::min(u, double(g.dims[a])));
    }
    if (outside) continue;
    for (std::size_t k = lo[2]; k <= hi[2]; ++k)
      for (std::size_t j = lo[1]; j <= hi[1]; ++j)
        for (std::size_t i = lo[0]; i <= hi[0]; ++i) {
          const glm::dvec3 x = g.corner_position(i, j, k);
          if (aniso) {
            const AnisotropicKernel& K = kernels[n];
            const double q = K.q(x - K.centre);
            if (q < 1.0) phi[g.corner_index(i, j, k)] += volume * K.amplitude * kernels::poly6(q * h2, h);
            continue;
          }
          const glm::dvec3 d = x - p.position;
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

void smooth_mesh(SurfaceMesh& m, unsigned iterations) {
  if (iterations == 0 || m.triangles.empty()) return;
  const std::size_t n = m.positions.size();
  // Each undirected edge once, with how many triangles use it (1: an open edge).
  std::unordered_map<std::uint64_t, int> uses;
  for (const glm::uvec3& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      ++uses[(std::uint64_t(std::min(a, b)) << 32) | std::max(a, b)];
    }
  std::vector<std::uint32_t> start(n + 1, 0), nbr;
  std::vector<char> fixed(n, 0);
  for (const auto& [key, count] : uses) {
    ++start[(key >> 32) + 1], ++start[(key & 0xffffffffu) + 1];
    if (count == 1) fixed[key >> 32] = fixed[key & 0xffffffffu] = 1;
  }
  for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];  // each vertex's first neighbour
  nbr.resize(start[n]);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  // In key order, so the neighbours' sums are the same run after run.
  std::vector<std::uint64_t> keys;
  keys.reserve(uses.size());
  for (const auto& [key, count] : uses) keys.push_back(key);
  std::sort(keys.begin(), keys.end());
  for (std::uint64_t key : keys) {
    const auto a = static_cast<std::uint32_t>(key >> 32), b = static_cast<std::uint32_t>(key & 0xffffffffu);
    nbr[fill[a]++] = b, nbr[fill[b]++] = a;
  }
  std::vector<glm::dvec3> next(n);
  const auto step = [&](double f) {
    for (std::size_t i = 0; i < n; ++i) {
      next[i] = m.positions[i];
      if (fixed[i] || start[i + 1] == start[i]) continue;
      glm::dvec3 mean(0.0);
      for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) mean += m.positions[nbr[k]];
      mean /= double(start[i + 1] - start[i]);
      next[i] += f * (mean - m.positions[i]);
    }
    m.positions.swap(next);
  };
  for (unsigned it = 0; it < iterations; ++it) step(kTaubinLambda), step(kTaubinMu);
  std::vector<glm::dvec3> acc(n, glm::dvec3(0.0));
  for (const glm::uvec3& t : m.triangles) {
    const glm::dvec3 f = glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]);
    for (int c = 0; c < 3; ++c) acc[t[c]] += f;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double len = glm::length(acc[i]);
    m.normals[i] = len > 0.0 ? acc[i] / len : glm::dvec3(0.0);
  }
}

MeshShape mesh_shape(const SurfaceMesh& m) {
  MeshShape out;
  out.triangles = m.triangles.size();
  // Union-find over the vertices, joined along each triangle's edges.
  UnionFind sets(m.positions.size());
  for (const glm::uvec3& t : m.triangles) {
    sets.join(t[0], t[1]), sets.join(t[0], t[2]);
    const glm::dvec3 &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
    out.volume += glm::dot(a, glm::cross(b, c)) / 6.0;
  }
  std::unordered_map<std::uint32_t, std::size_t> size;
  for (const glm::uvec3& t : m.triangles) ++size[sets.find(t[0])];
  out.components = size.size();
  for (const auto& [root, n] : size) out.largest = std::max(out.largest, n);
  return out;
}

}  // namespace fluid
