// metrics.h - measures of one snapshot or surface: density error, surface distance, centre of
// mass, position RMS by id, quantiles, the free surface and the surge front.
#pragma once

#include "fluid/backend.h"
#include "fluid/scene.h"
#include "fluid/surface.h"

#include <optional>
#include <vector>

namespace fluid {

struct DensityError {
  double mean = 0.0;  // mean |rho - rho_0| / rho_0 over the particles
  double max = 0.0;   // largest |rho - rho_0| / rho_0
};
DensityError density_error(const Snapshot& s, double rest_density);

// Mean distance from the vertices of `from` to the triangles of `to` (exact point-to-triangle
// distance, triangles binned on a uniform grid). Empty meshes: 0 if both are, else infinity.
double mean_vertex_to_mesh_distance(const SurfaceMesh& from, const SurfaceMesh& to);
// The symmetric mean: (d(a -> b) + d(b -> a)) / 2.
double surface_distance(const SurfaceMesh& a, const SurfaceMesh& b);

glm::dvec3 centre_of_mass(const std::vector<Particle>& ps);  // equal masses
// RMS of |x_a - x_b| over particles matched by id; nullopt when the id sets differ.
std::optional<double> position_rms_by_id(const std::vector<Particle>& a, const std::vector<Particle>& b);

// The q-quantile (q in [0, 1], nearest rank) of the values; NaN for none.
double quantile(std::vector<double> v, double q);

// The free surface's height of a resting liquid: the 99th percentile of the particles' y plus
// half a spacing (the surface lies half a spacing beyond the outer layer).
double free_surface_height(const std::vector<Particle>& ps, double spacing);

// The surge front of a dam break moving towards +x: the 99.5th percentile of x among the
// particles within 2h of the floor (domain.min.y), plus half a spacing; NaN when none is there.
double surge_front(const std::vector<Particle>& ps, const Scene& scene);

}  // namespace fluid
