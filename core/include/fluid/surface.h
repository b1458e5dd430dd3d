// surface.h - the liquid's surface as a triangle mesh (docs/method.md §3): a volume-fraction field
// splatted from the particles onto a grid, then marching cubes. Double-precision CPU reference.
#pragma once

#include "fluid/scene.h"
#include "fluid/state.h"

#include <glm/vec3.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace fluid {

// The field is the liquid's volume fraction,
//   phi(x) = sum_j (m / rho_0) W_poly6(x - x_j, h),
// ~1 inside the liquid (the seeded lattice sums to exactly 1 by the choice of m) and 0 beyond h
// of every particle. The surface is where it falls to half its interior value: for a flat
// seeded block that is the block's face, half a spacing beyond the outer particle layer.
inline constexpr double kSurfaceIso = 0.5;
inline constexpr double kSurfaceCellRatio = 0.7;  // cell / particle spacing, as in the paper
// Vertices stay this fraction of a cell away from the corners, so that a corner value equal to
// the iso level cannot collapse a triangle to a point; the surface moves by at most this.
inline constexpr double kSurfaceMinT = 1e-3;

// Cubic cells; corner (i, j, k) is at origin + cell (i, j, k), i <= dims.x etc.
struct SurfaceGrid {
  glm::dvec3 origin{0.0};
  double cell = 0.0;
  glm::uvec3 dims{0u};  // cells per axis

  std::size_t corners() const { return std::size_t(dims.x + 1) * std::size_t(dims.y + 1) * std::size_t(dims.z + 1); }
  // x fastest, then y, then z.
  std::size_t corner_index(std::size_t i, std::size_t j, std::size_t k) const {
    return i + std::size_t(dims.x + 1) * (j + std::size_t(dims.y + 1) * k);
  }
  glm::dvec3 corner_position(std::size_t i, std::size_t j, std::size_t k) const {
    return origin + cell * glm::dvec3(double(i), double(j), double(k));
  }
};

// The domain grown by h on every side, so that liquid resting on a wall (whose field is ~0.5 at
// the wall) still gets a closed surface; cell = cell_ratio * fluid.spacing. Throws
// std::invalid_argument for a non-positive ratio or a grid of more than 2^27 corners.
SurfaceGrid make_surface_grid(const Scene& scene, double cell_ratio);

// Yu and Turk's (2013) anisotropic kernel of one particle (scene.surface.anisotropic): the
// field's term W = (m / rho_0) amplitude W_poly6 at q = (x - centre)^T shape (x - centre), for
// q < 1, an ellipsoid that lies within h of the particle, so that the round kernel's neighbour
// walks and brick marking serve it unchanged. From the weights w_j = 1 - (r_j / h)^3 of the
// particles within h (itself included), their weighted mean x_w and covariance C:
//   - C's eigenvalues s1 >= s2 >= s3 (Jacobi rotations), each raised to s1 / k_r^2 (k_r =
//     surface.max_stretch), give the radii' ratios sqrt(s_k / s1) (1 along the widest spread);
//   - the weight of the other particles W = sum_{j != i} w_j blends iso- to anisotropic by
//     b = clamp((W - 2) / (5 - 2), 0, 1) (FLUID_ANISO_WEIGHT_LO / HI): spray, pairs and lines
//     of particles keep the round kernel, as with Yu and Turk's N_eps, but continuously (a count
//     threshold would flip with one neighbour at h, and with it the mesh between backends);
//   - centre = x + lambda b (x_w - x) (lambda = surface.centre_smoothing), radii r_k = R (1 + b (ratio_k
//     - 1)) with R = h - |centre - x|, amplitude = h^3 / (r1 r2 r3), so that every kernel holds
//     the same volume; shape = sum_k e_k e_k^T / r_k^2.
// Inside the liquid C is round and the kernel is W_poly6 at the particle, as without anisotropy.
struct AnisotropicKernel {
  glm::dvec3 centre{0.0};
  double amplitude = 1.0;
  double shape[6] = {0, 0, 0, 0, 0, 0};  // xx, yy, zz, xy, xz, yz (1 / m^2)
  double q(const glm::dvec3& d) const {  // d = x - centre
    return shape[0] * d.x * d.x + shape[1] * d.y * d.y + shape[2] * d.z * d.z +
           2.0 * (shape[3] * d.x * d.y + shape[4] * d.x * d.z + shape[5] * d.y * d.z);
  }
};
// The kernel of a particle at x from its neighbourhood's sums: w_others = sum_{j != i} w_j, mean
// x_w and covariance (both weighted by w, itself included). surface_anisotropy.hlsl step for step.
AnisotropicKernel anisotropic_kernel(const Scene& scene, const glm::dvec3& x, double w_others, const glm::dvec3& mean,
                                     const double covariance[6]);
// Every particle's (non-finite ones get the round kernel at their position).
std::vector<AnisotropicKernel> anisotropic_kernels(const Scene& scene, const std::vector<Particle>& particles);

// phi at every corner of the grid ((dims + 1)^3 values, x fastest). Each particle splats into
// the corners within h of it, so the cost follows the liquid; non-finite particles are skipped.
// With scene.surface.anisotropic each particle's term is its anisotropic kernel's.
std::vector<double> surface_field(const Scene& scene, const SurfaceGrid& grid, const std::vector<Particle>& particles);

struct SurfaceMesh {
  std::vector<glm::dvec3> positions, normals;  // unit normals, out of the liquid
  std::vector<glm::uvec3> triangles;           // counter-clockwise seen from outside
  // Per vertex, the grid edge it lies on: 3 x (corner index of its lower end) + axis. Vertices
  // are welded, so every key appears once; backends' meshes are matched vertex by vertex on it.
  std::vector<std::uint32_t> edges;
};

// Where the field has no gradient (a flat field), a vertex's normal is zero: give it the
// normalised sum of its triangles' face normals instead (area-weighted).
void fill_flat_normals(SurfaceMesh& mesh);

// Marching cubes over corner values (inside where value >= iso). Vertices are welded: one per
// crossed grid edge. The surface is open where the inside reaches the grid's border.
SurfaceMesh marching_cubes(const SurfaceGrid& grid, const std::vector<double>& corner_values, double iso);

// The iso-kSurfaceIso surface of the particles' field on make_surface_grid(scene, cell_ratio).
SurfaceMesh extract_surface(const Scene& scene, const std::vector<Particle>& particles,
                            double cell_ratio = kSurfaceCellRatio);

// Taubin's (1995) lambda|mu smoothing of a welded mesh, `iterations` times: each vertex moves by
// lambda = 0.5, then by mu = -0.53, times the umbrella Laplacian (the mean of its neighbours
// along edges, less itself), a low-pass filter that removes the lattice's and the particles'
// bumps (the short wavelengths) without the shrinking of plain Laplacian smoothing. Vertices on
// an open edge (where the liquid meets the grid's border) stay. Then every vertex's normal is
// the area-weighted mean of its triangles' (the field's gradient belongs to the unsmoothed
// mesh). surface.mesh_smoothing applies it to every backend's mesh (Backend::extract_surface).
void smooth_mesh(SurfaceMesh& mesh, unsigned iterations);
inline constexpr double kTaubinLambda = 0.5, kTaubinMu = -0.53;

// How a mesh holds together: its connected components (triangles sharing a vertex), the
// largest one's triangles, and the volume it encloses (the divergence theorem, sum of
// a . (b x c) / 6 over the triangles: exact for a closed mesh, and for one open only where the
// liquid meets the grid's border, the border's faces left out).
struct MeshShape {
  std::size_t triangles = 0, components = 0, largest = 0;  // largest: its triangles
  double volume = 0.0;                                     // m^3
  double largest_share() const { return triangles ? double(largest) / double(triangles) : 0.0; }
};
MeshShape mesh_shape(const SurfaceMesh& mesh);

// Wavefront OBJ (v, vn, f a//a b//b c//c) and binary little-endian PLY (float x y z nx ny nz,
// faces as uchar-counted int lists); both go through path.tmp and a rename.
void write_obj(const std::string& path, const SurfaceMesh& mesh);
void write_mesh_ply(const std::string& path, const SurfaceMesh& mesh);

}  // namespace fluid
