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
//   Conservative: rho_i = sum_j m W_spiky and a_i = -sum_j m (p_i / rho_i^2 + p_j / rho_j^2)
//     grad W_spiky: the force is the gradient of the liquid's internal energy (it takes the
//     gradient of the kernel the density uses), so a liquid at rest stays at rest and no energy is
//     gained. Spiky rather than poly6, whose gradient vanishes at r = 0 and lets particles pair up
//     under pressure (measured: half the particles of a resting column coincided). The default.
//   Paper: eq. (11), f_i = -sum_j m (p_i + p_j) / (2 rho_j) grad W_spiky, as the paper (Müller et
//     al. 2003). Its force is not the gradient of any energy of the poly6 density: a still tank
//     gains kinetic energy (README, "Validation"). Its density is poly6's.
enum class PressureForce { Conservative, Paper };
const char* pressure_force_name(PressureForce f);
// s of the walls' pressure force a = -s (p_i / rho_i^2) rho_0 grad(share) (kernels.h, wall_share),
// chosen so that the wall term is the gradient of the same internal energy as the pair force:
// 1 for the conservative force; 1/2 for eq. (11), whose pair force is that of half the stiffness
// (it gives grad p / 2 in the bulk). With 1 there, the wall term does net work on a still tank.
inline double wall_force_scale(PressureForce f) { return f == PressureForce::Paper ? 0.5 : 1.0; }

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
// particles per second at `speed` between `start` and `stop` (s).
struct Emitter {
  glm::dvec3 position{0.0};
  glm::dvec3 direction{0.0, -1.0, 0.0};
  double speed = 1.0;
  double radius = 0.05;
  double rate = 1000.0;
  double start = 0.0;
  double stop = 1.0;
};

struct Scene {
  std::string name;  // from the file name, or "scene"
  Box domain;
  glm::dvec3 gravity{0.0, -9.81, 0.0};
  FluidParams fluid;
  std::vector<Box> blocks;  // boxes filled with particles at the spacing
  TimeParams time;
  double collision_coefficient = 1.0;  // the paper's c in [1, 2]
  // The walls as liquid at rest density beyond them (kernels.h): their share of a near-wall
  // particle's density, and the pressure force that share implies. Without it, near-wall
  // particles miss up to half their neighbours, get squeezed and gain energy.
  bool wall_pressure = true;
  OutputParams output;
  TerrainSpec terrain;
  std::vector<Emitter> emitters;
  SurfaceParams surface;
  RenderParams render;

  double h() const { return fluid.smoothing_ratio * fluid.spacing; }
  // m = rho_0 / sum_j W(x_j, h) over the initial cubic lattice, W the density kernel: the mass
  // that makes the seeded liquid start exactly at rest density inside. (rho_0 spacing^3 would
  // start it at +1.0% (poly6) or +9.6% (spiky) at h = 2 spacing: a pressure shock at t = 0.)
  double particle_mass() const;
  // 1 / sum_j W_poly6(x_j, h) over the same lattice: each particle's volume in the surface field
  // sum_j V W_poly6, so that the field is 1 inside the seeded liquid whatever the density kernel.
  double particle_volume() const;
  // The walls' density share is scaled by this so that a seeded lattice layer half a spacing
  // from a wall starts at rho_0 exactly, like the interior (the continuum integral of
  // kernels.h over-counts the discrete lattice beyond the wall by ~13% at h = 2 spacing).
  double wall_scale() const;
  // The kernel of the density sum: poly6 with PressureForce::Paper, spiky with Conservative.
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
