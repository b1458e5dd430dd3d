// scene.h - a simulation scene: what the JSON scene file describes, validated, in SI units.
// Read from JSON in scene_read.cpp, its values checked in scene_validate.cpp; the terrain's part
// of it is terrain_spec.h's (the map it describes is built by terrain.h, which depends on this
// header and not the other way round).
#pragma once

#include "fluid/kernels.h"
#include "fluid/terrain_spec.h"

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <limits>
#include <string>
#include <vector>

namespace fluid {

// Thrown for any invalid scene; the message names the field, the value and what is allowed.
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Box {
  glm::dvec3 min{0.0};
  glm::dvec3 max{0.0};
};

// The pressure force (README, "Pressure force"):
//   Conservative: rho_i = sum_j m W_cubic and a_i = -sum_j m (p_i / rho_i^2 + p_j / rho_j^2)
//     grad W_cubic: the force is the gradient of the liquid's internal energy (it takes the
//     gradient of the kernel the density uses), so a liquid at rest stays at rest and no energy is
//     gained. The cubic spline, as the established WCSPH codes use it (kernels.h). The default.
//   Paper: eq. (11), f_i = -sum_j m (p_i + p_j) / (2 rho_j) grad W_spiky, as the paper (Müller et
//     al. 2003). Its force is not the gradient of any energy of the poly6 density: a still tank
//     gains kinetic energy (README, "Validation"). Its density is poly6's.
enum class PressureForce { Conservative, Paper };
const char* pressure_force_name(PressureForce f);

// The solid boundaries (the box's walls and the terrain) as boundary particles: the solid within
// h of the liquid's space sampled once, at set-up, on the seeding lattice (boundary.h), each
// sample a particle of the liquid's mass frozen in place (Adami et al. 2012's dummy particles).
// They add to a liquid particle's density and push with the pressure extrapolated to them
// hydrostatically, p_b = p_i + rho_i g . (x_b - x_i) (Adami et al. 2012, eq. 27, for a wall at
// rest), so that a resting column is held at rho_0 g. The paper's collision still keeps every
// particle out of the solid.
struct BoundaryParams {
  bool particles = true;  // false: collision only (the liquid misses neighbours at walls)
  // mu_b of the friction a_i += mu_b / rho_i sum_b m (0 - v_i) / rho_b lap W_visc (eq. 14 with
  // the wall at rest): 0 is free-slip, larger values approach no-slip (docs/method.md, "Friction").
  double viscosity = 0.0;
  // beta of the liquid's adhesion to the walls and the terrain (Akinci et al. 2013, with each
  // boundary sample's Psi_b = m): 0 (the default) leaves it out.
  double adhesion = 0.0;
};

enum class Solver { Wcsph, Dfsph };
const char* solver_name(Solver s);  // "wcsph", "dfsph"

struct FluidParams {
  double rest_density = 1000.0;  // rho_0, kg/m^3
  double stiffness = 1000.0;     // k of eq. (12), p = k (rho - rho_0), m^2/s^2
  double viscosity = 0.1;        // mu of eq. (14), Pa s
  double spacing = 0.02;         // initial particle spacing, m
  double smoothing_ratio = 2.0;  // h = smoothing_ratio * spacing
  // p = k max(rho - rho_0, 0) instead of eq. (12)'s k (rho - rho_0): without boundary particles,
  // particles at walls and at the free surface have a density deficit, and the negative pressure
  // of eq. (12) pulls them into clumps (tensile instability). On by default; false gives eq. (12).
  bool clamp_negative_pressure = true;
  PressureForce pressure_force = PressureForce::Conservative;
  // gamma of the surface tension of Akinci, Akinci and Teschner 2013 (cohesion and curvature
  // between particles, kernels.h): 0 (the default) leaves it out of the step.
  double surface_tension = 0.0;
  // alpha of Monaghan's (1992) artificial viscosity between liquid particles that approach each
  // other: a_i -= sum_j m Pi_ij grad W, Pi_ij = -alpha c_s mu_ij / rho_ij, mu_ij = (h/2) v_ij . r_ij /
  // (r^2 + 0.01 (h/2)^2) where v_ij . r_ij < 0. It damps the acoustic noise that the boundary
  // pressure (not the gradient of an energy) pumps up at low viscosity; 0 leaves it out
  // (docs/method.md, "Artificial viscosity").
  double artificial_viscosity = 0.02;
  // The pressure solver (docs/method.md, "DFSPH"): Wcsph, the state equation of eq. (12) with the
  // explicit step; Dfsph, Bender and Koschier's (2015, 2017) divergence-free SPH, whose two
  // Jacobi solves keep the velocity field divergence-free and the density at rho_0, stiffness
  // unused. With Dfsph the step's bound is the CFL on the velocity alone.
  Solver solver = Solver::Wcsph;
  // The constant-density solve stops when the mean of max(rho* / rho_0 - 1, 0) over the liquid
  // is at most this (0.05%: SPlisHSPlasH's examples' maxError), after at least min_iterations;
  // the divergence solve when the mean density change over a step is at most divergence_error
  // (0.1%, SPlisHSPlasH's maxErrorV), after at least one. Both stop at max_iterations.
  double density_error = 5e-4;
  double divergence_error = 1e-3;
  std::uint32_t min_iterations = 2;
  std::uint32_t max_iterations = 100;
  // DFSPH's XSPH velocity smoothing (docs/method.md, "DFSPH"; SPlisHSPlasH's Viscosity_XSPH):
  // a_i += (xsph / dt') sum_j (m / rho_j) (v_j - v_i) W_ij over the liquid, dt' the last step's
  // dt; 0.01 as SPlisHSPlasH's examples. It damps the particles' disorder, which nothing else
  // damps in DFSPH (no artificial viscosity). WCSPH leaves it out.
  double xsph = 0.01;
};

struct TimeParams {
  double duration = 1.0;     // simulated seconds
  std::optional<double> dt;  // fixed step, s; when absent the step is adaptive
  double cfl = 0.4;          // lambda of the CFL and force bounds (adaptive step)
};

struct OutputParams {
  double every = 0.02;    // simulated seconds between outputs
  bool particles = true;  // write a PLY snapshot per output
  bool surface = false;   // write the liquid's surface mesh (OBJ and PLY) per output
};

struct SurfaceParams {
  double cell_ratio = 0.7;  // surface grid cell = cell_ratio x fluid.spacing (the paper's 0.7)
  // Yu and Turk's (2013) anisotropic kernels: each particle's kernel stretched along the spread
  // of its neighbours and centred on their smoothed mean (surface.h, anisotropic_kernels);
  // false: every kernel round, W_poly6 at the particle (docs/method.md §3).
  bool anisotropic = false;
  double max_stretch = 4.0;        // k_r: a kernel's longest radius over its shortest, [1, 8]
  double centre_smoothing = 0.15;  // lambda of the centres: x + lambda (mean - x), [0, 1]
  // Iterations of Taubin's lambda|mu smoothing of the mesh (surface.h, smooth_mesh), [0, 50]:
  // 0 leaves the marching-cubes mesh as it is.
  std::uint32_t mesh_smoothing = 0;
};

// How pictures of the scene are taken (fluidsim --render, fluidview).
struct RenderParams {
  std::uint32_t width = 960, height = 540;  // pixels
  // Both or neither; neither: default_camera (camera.h) frames the domain.
  std::optional<glm::dvec3> camera_position, camera_target;
  double fov_deg = 45.0;   // vertical field of view
  bool particles = false;  // draw the particles as spheres coloured by speed
  bool surface = true;     // draw the liquid's surface mesh
  bool terrain = true;     // draw the terrain (false, or no terrain: the domain's floor)
};

// A stream of particles: a disc of `radius` at `position`, facing `direction`, emitting `rate`
// particles per second at `speed` between `start` and `stop` (s; by default until time.duration).
struct Emitter {
  glm::dvec3 position{0.0};
  glm::dvec3 direction{0.0, -1.0, 0.0};
  double speed = 1.0;
  double radius = 0.05;
  double rate = 1000.0;
  double start = 0.0;
  double stop = std::numeric_limits<double>::infinity();  // until the run's end (min(stop, duration))
};

struct Scene {
  std::string name = "scene";  // from the file name, or "scene"
  Box domain;
  glm::dvec3 gravity{0.0, -9.81, 0.0};
  FluidParams fluid;
  std::vector<Box> blocks;  // boxes filled with particles at the spacing
  TimeParams time;
  double collision_coefficient = 1.0;  // the paper's c in [1, 2]
  BoundaryParams boundary;
  OutputParams output;
  TerrainSpec terrain;
  std::vector<Emitter> emitters;
  SurfaceParams surface;
  RenderParams render;

  double h() const { return fluid.smoothing_ratio * fluid.spacing; }
  // m = rho_0 / sum_j W(x_j, h) over the initial cubic lattice, W the density kernel: the mass
  // that makes the seeded liquid start exactly at rest density inside. For the cubic spline at
  // h = 2 spacings it is rho_0 spacing^3 (1 + 3e-5), the liquid's true mass; for poly6 (eq. 11)
  // rho_0 spacing^3 / 1.010.
  double particle_mass() const;
  // 1 / sum_j W_poly6(x_j, h) over the same lattice: each particle's volume in the surface field
  // sum_j V W_poly6, so that the field is 1 inside the seeded liquid whatever the density kernel.
  double particle_volume() const;
  // The kernel of the density sum: poly6 with PressureForce::Paper, cubic with Conservative.
  kernels::DensityKernel density_kernel() const;
  // Particles the scene can hold at once: the seeded blocks plus every emitter's
  // ceil(rate * (min(stop, time.duration) - start)).
  std::size_t capacity() const;
};

// Parse and validate a scene from JSON text; `source` names it in error messages, and relative
// terrain paths are resolved against its folder (the current directory when it has none).
Scene parse_scene(const std::string& json_text, const std::string& source = "scene");
// Read and parse a scene file; a missing or unreadable file is a SceneError.
Scene load_scene(const std::string& path);
// The same with fields overridden (fluidsim --set): each "FIELD=VALUE", FIELD a dotted path into
// the JSON ("fluid.spacing", "blocks.0.max", "surface.anisotropic"), VALUE JSON (a string where
// it does not parse: "fluid.solver=dfsph"), written before the scene is read and checked, so a
// bad value gets the field's own error. Throws SceneError for a malformed FIELD=VALUE or a path
// through a value that is not an object or list.
Scene load_scene(const std::string& path, const std::vector<std::string>& sets);
// Check the ranges and consistency of a scene built in code (parse_scene calls it too).
void validate_scene(const Scene& scene);

// Limits of the scene format, shared by validation and its messages.
struct SceneLimits {
  static constexpr double min_smoothing_ratio = 1.0;
  static constexpr double max_smoothing_ratio = 4.0;
  static constexpr double min_cfl = 1e-3;
  static constexpr double max_cfl = 1.0;
  static constexpr std::size_t max_particles = 1u << 24;  // 16.7M, far above any device here
  static constexpr std::size_t max_cells = 1u << 26;
  static constexpr std::uint32_t max_terrain_resolution = 4096;  // texels per axis of the height map
  static constexpr std::uint32_t min_render_size = 16;           // pixels per axis of a picture
  static constexpr std::uint32_t max_render_size = 8192;
  static constexpr double min_fov_deg = 1.0;
  static constexpr double max_fov_deg = 170.0;
};

}  // namespace fluid
