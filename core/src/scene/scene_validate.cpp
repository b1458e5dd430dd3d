// scene_validate.cpp - the ranges and consistency of a Scene's values, however it was filled in
// (read from a file by scene_read.cpp, or built in code): positive sizes, the limits of
// SceneLimits, blocks inside the domain and apart, emitters in the domain, the particle and cell
// budgets, the terrain's extents, resolution, shapes and files. Messages name the field, the value
// and what is allowed.
#include "fluid/scene.h"

#include "scene_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

namespace fluid {
namespace {

using scene_check::Ctx;

constexpr double kMaxStiffness = 1e9;

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string vec(const glm::dvec3& v) { return "[" + num(v.x) + ", " + num(v.y) + ", " + num(v.z) + "]"; }

std::string vec(const glm::dvec2& v) { return "[" + num(v.x) + ", " + num(v.y) + "]"; }
// Particles the emitters add over the run (double: the count is range-checked before use).
double emitted_particles(const Scene& s) {
  double n = 0.0;
  for (const Emitter& e : s.emitters)
    n += std::ceil(e.rate * std::max(0.0, std::min(e.stop, s.time.duration) - e.start));
  return n;
}

}  // namespace

void scene_check::validate(const Scene& s, const Ctx& c) {
  auto finite3 = [&](const glm::dvec3& v, const std::string& path) {
    for (int a = 0; a < 3; ++a)
      if (!std::isfinite(v[a])) c.fail(path, "value " + vec(v) + " is not finite");
  };
  static const char* const axis[3] = {"x", "y", "z"};

  finite3(s.domain.min, "domain.min");
  finite3(s.domain.max, "domain.max");
  for (int a = 0; a < 3; ++a)
    if (!(s.domain.max[a] > s.domain.min[a]))
      c.fail("domain", std::string("max must exceed min on every axis; on ") + axis[a] + ": min " +
                           num(s.domain.min[a]) + ", max " + num(s.domain.max[a]));
  finite3(s.gravity, "gravity");

  auto in_range = [&](double v, const std::string& path, bool ok, const std::string& allowed) {
    if (!std::isfinite(v)) c.fail(path, "value " + num(v) + " is not finite; allowed: " + allowed);
    if (!ok) c.fail(path, "value " + num(v) + " is out of range; allowed: " + allowed);
  };
  const FluidParams& f = s.fluid;
  in_range(f.rest_density, "fluid.rest_density", f.rest_density > 0, "> 0 (kg/m^3)");
  in_range(f.stiffness, "fluid.stiffness", f.stiffness > 0 && f.stiffness <= kMaxStiffness,
           "> 0 and <= " + num(kMaxStiffness) + " (m^2/s^2)");
  in_range(f.viscosity, "fluid.viscosity", f.viscosity >= 0, ">= 0 (Pa s)");
  in_range(f.artificial_viscosity, "fluid.artificial_viscosity",
           f.artificial_viscosity >= 0 && f.artificial_viscosity <= 1, "[0, 1] (0: none)");
  in_range(f.spacing, "fluid.spacing", f.spacing > 0, "> 0 (m)");
  in_range(f.density_error, "fluid.density_error", f.density_error >= 1e-6 && f.density_error <= 0.1,
           "[1e-6, 0.1] (a fraction of rho_0: 5e-4 is 0.05%)");
  in_range(f.divergence_error, "fluid.divergence_error", f.divergence_error >= 1e-6 && f.divergence_error <= 0.1,
           "[1e-6, 0.1] (a fraction of rho_0 per step)");
  in_range(f.xsph, "fluid.xsph", f.xsph >= 0 && f.xsph <= 0.5, "[0, 0.5] (DFSPH's XSPH coefficient; 0: none)");
  if (f.min_iterations > f.max_iterations)
    c.fail("fluid.min_iterations", "value " + std::to_string(f.min_iterations) + " exceeds fluid.max_iterations = " +
                                       std::to_string(f.max_iterations) + "; allowed: at most max_iterations");
  if (f.solver == Solver::Dfsph && f.pressure_force == PressureForce::Paper)
    c.fail("fluid.pressure_force",
           "\"paper\" is the state equation's force of eq. (11); with fluid.solver \"dfsph\" "
           "allowed: \"conservative\" (the cubic spline the solves use)");
  in_range(
      f.smoothing_ratio, "fluid.smoothing_ratio",
      f.smoothing_ratio >= SceneLimits::min_smoothing_ratio && f.smoothing_ratio <= SceneLimits::max_smoothing_ratio,
      "[" + num(SceneLimits::min_smoothing_ratio) + ", " + num(SceneLimits::max_smoothing_ratio) + "]");

  in_range(s.time.duration, "time.duration", s.time.duration > 0, "> 0 (s)");
  if (s.time.dt) in_range(*s.time.dt, "time.dt", *s.time.dt > 0, "> 0 (s)");
  in_range(s.time.cfl, "time.cfl", s.time.cfl >= SceneLimits::min_cfl && s.time.cfl <= SceneLimits::max_cfl,
           "[" + num(SceneLimits::min_cfl) + ", " + num(SceneLimits::max_cfl) + "]");
  in_range(s.collision_coefficient, "collision.coefficient",
           s.collision_coefficient >= 1.0 && s.collision_coefficient <= 2.0, "[1, 2]");
  in_range(s.boundary.viscosity, "boundary.viscosity", s.boundary.viscosity >= 0, ">= 0 (Pa s; 0 is free-slip)");
  in_range(s.boundary.adhesion, "boundary.adhesion", s.boundary.adhesion >= 0 && s.boundary.adhesion <= 100,
           "[0, 100] (0: none)");
  in_range(s.fluid.surface_tension, "fluid.surface_tension",
           s.fluid.surface_tension >= 0 && s.fluid.surface_tension <= 100, "[0, 100] (0: none)");
  if (s.boundary.adhesion > 0 && !s.boundary.particles)
    c.fail("boundary.adhesion", "needs boundary.particles: the liquid adheres to the boundary samples");
  in_range(s.output.every, "output.every", s.output.every > 0, "> 0 (s)");
  in_range(s.surface.cell_ratio, "surface.cell_ratio", s.surface.cell_ratio >= 0.25 && s.surface.cell_ratio <= 4.0,
           "[0.25, 4]");
  in_range(double(s.surface.mesh_smoothing), "surface.mesh_smoothing", s.surface.mesh_smoothing <= 50,
           "a whole number in [0, 50] (0: none)");
  in_range(s.surface.max_stretch, "surface.max_stretch", s.surface.max_stretch >= 1.0 && s.surface.max_stretch <= 8.0,
           "[1, 8] (the longest radius of a kernel over its shortest; 1: round)");
  in_range(s.surface.centre_smoothing, "surface.centre_smoothing",
           s.surface.centre_smoothing >= 0.0 && s.surface.centre_smoothing <= 1.0,
           "[0, 1] (0: kernels centred on their particles)");
  const RenderParams& r = s.render;
  const auto pixels = [&](std::uint32_t v, const std::string& path) {
    if (v < SceneLimits::min_render_size || v > SceneLimits::max_render_size)
      c.fail(path, "value " + std::to_string(v) + " is out of range; allowed: integers in [" +
                       std::to_string(SceneLimits::min_render_size) + ", " +
                       std::to_string(SceneLimits::max_render_size) + "] (pixels)");
  };
  pixels(r.width, "render.width");
  pixels(r.height, "render.height");
  in_range(r.fov_deg, "render.camera.fov_deg",
           r.fov_deg >= SceneLimits::min_fov_deg && r.fov_deg <= SceneLimits::max_fov_deg,
           "[" + num(SceneLimits::min_fov_deg) + ", " + num(SceneLimits::max_fov_deg) + "] (degrees)");
  if (r.camera_position.has_value() != r.camera_target.has_value())
    c.fail("render.camera", "give 'position' and 'target' together, or neither");
  if (r.camera_position) {
    finite3(*r.camera_position, "render.camera.position");
    finite3(*r.camera_target, "render.camera.target");
    if (*r.camera_position == *r.camera_target)
      c.fail("render.camera.target", "value " + vec(*r.camera_target) + " is the camera's position; it must differ");
  }
  // Bounds on the work a scene asks for, so that a typo cannot turn into a run that never ends.
  in_range(s.output.every, "output.every", s.output.every >= 1e-6 * s.time.duration,
           ">= 1e-6 x time.duration (at most a million outputs)");
  if (s.time.dt)
    in_range(*s.time.dt, "time.dt", *s.time.dt >= 1e-9 * s.time.duration,
             ">= 1e-9 x time.duration (at most a billion steps)");
  // The name becomes the default output folder out/<name>: a plain folder name only.
  if (s.name.empty() || s.name == "." || s.name == ".." || s.name.find_first_of("/\\") != std::string::npos ||
      std::any_of(s.name.begin(), s.name.end(), [](char ch) { return static_cast<unsigned char>(ch) < 0x20; }))
    c.fail("name", "'" + s.name + "' is not allowed; a name is a plain folder name (no '/', '\\', '.' or '..')");

  if (s.blocks.empty() && s.emitters.empty())
    c.fail("blocks",
           "the scene has no particles: 'blocks' must list at least one box {\"min\": [..], \"max\": [..]}, "
           "or 'emitters' at least one emitter");

  const double sp = f.spacing;
  double total = 0.0;
  for (std::size_t i = 0; i < s.blocks.size(); ++i) {
    const Box& b = s.blocks[i];
    const std::string path = "blocks[" + std::to_string(i) + "]";
    finite3(b.min, path + ".min");
    finite3(b.max, path + ".max");
    double count = 1.0;
    for (int a = 0; a < 3; ++a) {
      if (!(b.max[a] > b.min[a]))
        c.fail(path, std::string("max must exceed min on every axis; on ") + axis[a] + ": min " + num(b.min[a]) +
                         ", max " + num(b.max[a]));
      if (b.min[a] < s.domain.min[a] || b.max[a] > s.domain.max[a])
        c.fail(path, "box " + vec(b.min) + " - " + vec(b.max) + " is outside the domain " + vec(s.domain.min) + " - " +
                         vec(s.domain.max) + " on " + axis[a]);
      // Same lattice count as seed_particles.
      const double n = std::floor((b.max[a] - b.min[a]) / sp + 1e-9);
      if (n < 1.0)
        c.fail(path, std::string("holds no particles: its extent on ") + axis[a] + " (" + num(b.max[a] - b.min[a]) +
                         ") is less than fluid.spacing (" + num(sp) +
                         "); every axis must be at least one spacing wide");
      count *= n;
    }
    total += count;
  }
  for (std::size_t i = 0; i < s.blocks.size(); ++i)
    for (std::size_t j = i + 1; j < s.blocks.size(); ++j) {
      const Box &p = s.blocks[i], &q = s.blocks[j];
      bool overlap = true;  // touching faces are allowed
      for (int a = 0; a < 3; ++a) overlap = overlap && p.min[a] < q.max[a] && q.min[a] < p.max[a];
      if (overlap)
        c.fail("blocks", "blocks[" + std::to_string(i) + "] and blocks[" + std::to_string(j) +
                             "] overlap; blocks must not overlap (touching faces are allowed)");
    }
  for (std::size_t i = 0; i < s.emitters.size(); ++i) {
    const Emitter& e = s.emitters[i];
    const std::string path = "emitters[" + std::to_string(i) + "]";
    finite3(e.position, path + ".position");
    for (int a = 0; a < 3; ++a)
      if (e.position[a] < s.domain.min[a] || e.position[a] > s.domain.max[a])
        c.fail(path + ".position", "value " + vec(e.position) + " is outside the domain " + vec(s.domain.min) + " - " +
                                       vec(s.domain.max) + " on " + axis[a]);
    finite3(e.direction, path + ".direction");
    if (e.direction == glm::dvec3(0.0))
      c.fail(path + ".direction", "value [0, 0, 0] is out of range; allowed: any non-zero vector");
    in_range(e.speed, path + ".speed", e.speed > 0, "> 0 (m/s)");
    in_range(e.radius, path + ".radius", e.radius >= 0.5 * sp, ">= fluid.spacing / 2 = " + num(0.5 * sp) + " (m)");
    in_range(e.rate, path + ".rate", e.rate > 0, "> 0 (particles/s)");
    in_range(e.start, path + ".start", e.start >= 0, ">= 0 (s)");
    if (!std::isinf(e.stop) || e.stop < 0)  // +infinity: the C++ default, until time.duration
      in_range(e.stop, path + ".stop", e.stop > e.start, "> start = " + num(e.start) + " (s)");
  }
  const double emitted = emitted_particles(s);
  if (total + emitted > static_cast<double>(SceneLimits::max_particles)) {
    if (emitted == 0.0)
      c.fail("blocks", "the blocks hold " + num(total) + " particles at fluid.spacing " + num(sp) + "; at most " +
                           std::to_string(SceneLimits::max_particles) +
                           " are allowed (increase fluid.spacing or shrink blocks)");
    c.fail("emitters", "the blocks hold " + num(total) + " particles at fluid.spacing " + num(sp) +
                           " and the emitters add " + num(emitted) +
                           " (rate x (min(stop, time.duration) - start)); at most " +
                           std::to_string(SceneLimits::max_particles) + " in all are allowed");
  }

  const double h = s.h();
  double cells = 1.0;
  for (int a = 0; a < 3; ++a) cells *= std::max(1.0, std::floor((s.domain.max[a] - s.domain.min[a]) / h));
  if (cells > static_cast<double>(SceneLimits::max_cells))
    c.fail("domain", "the grid has " + num(cells) + " cells of size h = fluid.smoothing_ratio * fluid.spacing = " +
                         num(h) + "; at most " + std::to_string(SceneLimits::max_cells) +
                         " are allowed (shrink the domain or increase fluid.spacing)");

  if (!s.terrain.present()) return;
  const TerrainSpec t = s.terrain.extents({s.domain.min.x, s.domain.min.z}, {s.domain.max.x, s.domain.max.z});
  const auto finite2 = [&](const glm::dvec2& v, const std::string& path) {
    if (!std::isfinite(v.x) || !std::isfinite(v.y)) c.fail(path, "value " + vec(v) + " is not finite");
  };
  finite2(t.min, "terrain.min");
  finite2(t.max, "terrain.max");
  if (!(t.max.x > t.min.x && t.max.y > t.min.y))
    c.fail("terrain", "max " + vec(t.max) + " must exceed min " + vec(t.min) + " on x and z");
  const glm::dvec2 dmin(s.domain.min.x, s.domain.min.z), dmax(s.domain.max.x, s.domain.max.z);
  const std::string dom = "the domain's x and z extents " + vec(dmin) + " - " + vec(dmax);
  if (t.min.x < dmin.x || t.min.y < dmin.y) c.fail("terrain.min", "value " + vec(t.min) + " is outside " + dom);
  if (t.max.x > dmax.x || t.max.y > dmax.y) c.fail("terrain.max", "value " + vec(t.max) + " is outside " + dom);
  const std::uint32_t max_res = SceneLimits::max_terrain_resolution;
  const bool png = t.source == TerrainSource::Png;
  if (!(png && t.resolution == glm::uvec2(0u)) &&
      (t.resolution.x < 1 || t.resolution.y < 1 || t.resolution.x > max_res || t.resolution.y > max_res))
    c.fail("terrain.resolution", "value [" + std::to_string(t.resolution.x) + ", " + std::to_string(t.resolution.y) +
                                     "] is out of range; allowed: [1, " + std::to_string(max_res) +
                                     "] texels per axis");

  if (t.source == TerrainSource::Shapes) {
    if (t.shapes.empty()) c.fail("terrain.shapes", "no shapes; list at least one");
    for (std::size_t i = 0; i < t.shapes.size(); ++i) {
      const TerrainShape& sh = t.shapes[i];
      const std::string path = "terrain.shapes[" + std::to_string(i) + "]";
      const auto positive = [&](double v, const char* key) { in_range(v, path + "." + key, v > 0, "> 0 (m)"); };
      const auto finite = [&](double v, const char* key) {
        in_range(v, path + "." + key, true, "a finite number (m)");
      };
      const auto direction = [&] {
        finite2(sh.direction, path + ".direction");
        if (sh.direction == glm::dvec2(0.0))
          c.fail(path + ".direction", "value [0, 0] is out of range; allowed: any non-zero [x, z]");
      };
      switch (sh.type) {
        case ShapeType::Plane: finite(sh.height, "height"); break;
        case ShapeType::Slope:
          in_range(sh.angle_deg, path + ".angle_deg", sh.angle_deg >= 0 && sh.angle_deg <= 89.9, "[0, 89.9] (degrees)");
          finite2(sh.point, path + ".point");
          direction();
          break;
        case ShapeType::Step:
          finite(sh.height, "height");
          finite2(sh.point, path + ".point");
          direction();
          break;
        case ShapeType::Pit:
          finite2(sh.point, path + ".point");
          positive(sh.radius, "radius");
          positive(sh.depth, "depth");
          break;
        case ShapeType::Ridges:
          direction();
          positive(sh.wavelength, "wavelength");
          finite(sh.amplitude, "amplitude");
          break;
        case ShapeType::Spikes:
          finite2(sh.point, path + ".point");
          positive(sh.spacing, "spacing");
          positive(sh.radius, "radius");
          finite(sh.height, "height");
          break;
        case ShapeType::Noise:
          positive(sh.wavelength, "wavelength");
          finite(sh.amplitude, "amplitude");
          break;
      }
    }
  } else {
    const std::string key = png ? "terrain.png" : "terrain.mesh";
    namespace fs = std::filesystem;
    std::error_code ec;
    if (t.path.empty()) c.fail(key + ".path", "no file given");
    if (!fs::exists(t.path, ec)) c.fail(key + ".path", "file not found: " + t.path);
    if (fs::is_directory(t.path, ec)) c.fail(key + ".path", t.path + " is a directory, not a file");
    if (png) {
      in_range(t.height_scale, "terrain.png.height_scale", true, "a finite number (m)");
      in_range(t.height_offset, "terrain.png.height_offset", true, "a finite number (m)");
    } else {
      in_range(t.mesh_scale, "terrain.mesh.scale", t.mesh_scale > 0, "> 0");
      finite3(t.mesh_offset, "terrain.mesh.offset");
    }
  }
}

std::size_t Scene::capacity() const {
  double seeded = 0.0;
  for (const Box& b : blocks) {
    double n = 1.0;
    for (int a = 0; a < 3; ++a)
      n *= std::max(0.0, std::floor((b.max[a] - b.min[a]) / fluid.spacing + 1e-9));  // as seed_particles
    seeded += n;
  }
  return static_cast<std::size_t>(seeded + emitted_particles(*this));
}

void validate_scene(const Scene& scene) {
  scene_check::validate(scene, Ctx(scene.name.empty() ? "scene" : scene.name));
}

}  // namespace fluid
