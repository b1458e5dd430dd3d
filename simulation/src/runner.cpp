#include "fluid/runner.h"

#include "fluid/emitters.h"
#include "fluid/policy.h"
#include "fluid/surface.h"

#include <glm/geometric.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>

namespace fluid {

namespace fs = std::filesystem;

namespace {

// What an earlier run left in the folder would mix with this run's outputs.
void clear_outputs(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const bool snapshot =
        name.rfind("particles_", 0) == 0 || name.rfind("surface_", 0) == 0 || name.rfind("frame_", 0) == 0;
    const auto ext = e.path().extension();
    const bool ours = (snapshot && (ext == ".ply" || ext == ".obj" || ext == ".png")) || name == "stats.csv" ||
                      name == "summary.json" ||
                      (e.path().extension() == ".tmp" && (snapshot || name.rfind("summary.json", 0) == 0));
    if (ours && e.is_regular_file()) fs::remove(e.path());
  }
}

[[noreturn]] void blow_up(std::uint64_t step, double t, const std::string& what) {
  throw std::runtime_error("the simulation blew up at step " + std::to_string(step) + " (t = " + std::to_string(t) +
                           " s): " + what + ". Lower fluid.stiffness or time.dt / time.cfl, or raise fluid.viscosity");
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

std::string where(const Particle& p) {
  return "particle " + std::to_string(p.id) + " at (" + num(p.position.x) + ", " + num(p.position.y) + ", " +
         num(p.position.z) + ")";
}

bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace

std::optional<std::string> find_blow_up(const Snapshot& snap, const Scene& scene) {
  const std::size_t n = snap.particles.size();
  // A non-finite position or velocity first: everything else follows from it.
  std::size_t bad = 0, first = n;
  for (std::size_t i = 0; i < n; ++i)
    if (!finite(snap.particles[i].position) || !finite(snap.particles[i].velocity))
      bad += 1, first = std::min(first, i);
  if (bad > 0) {
    const Particle& p = snap.particles[first];
    const bool pos = !finite(p.position);
    const glm::dvec3 v = pos ? p.position : p.velocity;
    return where(p) + " has a non-finite " + (pos ? "position" : "velocity") + " (" + num(v.x) + ", " + num(v.y) +
           ", " + num(v.z) + ")" + (bad > 1 ? " (" + std::to_string(bad) + " particles are non-finite)" : "");
  }
  const double limit = speed_limit(scene);
  std::size_t fastest = n;
  double top = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = glm::length(snap.particles[i].velocity);
    if (v > top) top = v, fastest = i;
  }
  if (top > limit)
    return where(snap.particles[fastest]) + " has speed " + num(top) + " m/s, over the scene's limit " + num(limit) +
           " m/s";
  const double rho0 = scene.fluid.rest_density, lo = min_density_ratio(scene), hi = kMaxDensityRatio;
  std::size_t worst = n;
  double worst_excess = 0.0;
  for (std::size_t i = 0; i < std::min(n, snap.density.size()); ++i) {
    const double r = snap.density[i] / rho0;
    const double excess = !std::isfinite(r) ? std::numeric_limits<double>::infinity()
                          : r > hi          ? r / hi
                          : r < lo          ? lo / r
                                            : 0.0;
    if (excess > worst_excess) worst_excess = excess, worst = i;
  }
  if (worst < n)
    return where(snap.particles[worst]) + " has density ratio rho/rho0 = " + num(snap.density[worst] / rho0) +
           ", outside [" + num(lo) + ", " + num(hi) + "]";
  return std::nullopt;
}

RunSummary run_simulation(Backend& backend, const RunConfig& config) {
  const Plan& plan = backend.plan();
  const Scene& scene = plan.scene;
  const double end_time = config.time.value_or(scene.time.duration);
  const double mass = scene.particle_mass();

  std::unique_ptr<StatsCsv> csv;
  const bool files = !config.out_dir.empty();
  if (files) {
    fs::create_directories(config.out_dir);
    clear_outputs(config.out_dir);
    csv = std::make_unique<StatsCsv>((fs::path(config.out_dir) / "stats.csv").string());
  }

  RunSummary summary;
  summary.scene = scene.name;
  summary.backend = backend.name();
  summary.device = backend.device_name();
  summary.particles = plan.n_particles;
  summary.capacity = plan.n_particles;

  std::uint64_t output_index = 0;
  // One output: a stats row and (if asked) a PLY; a non-finite particle stops the run after it
  // is written, so the outputs show the state that failed.
  const auto output = [&](const Snapshot& snap, std::uint64_t step, double t, double dt) {
    const StatsRow row = compute_stats(snap, mass, step, t, dt, &plan.terrain, scene.domain.min.y);
    summary.particles = snap.particles.size();
    summary.max_speed = std::max(summary.max_speed, row.max_speed);
    summary.nan_count = row.nan_count;
    if (csv) csv->write(row);
    char name[64];
    if (files && scene.output.particles) {
      std::snprintf(name, sizeof name, "particles_%05llu.ply", static_cast<unsigned long long>(output_index));
      write_ply((fs::path(config.out_dir) / name).string(), snap);
    }
    const bool surface_files = files && scene.output.surface;
    std::optional<SurfaceMesh> mesh;
    if (surface_files || (config.frame && config.frame_surface)) mesh = backend.extract_surface();
    if (surface_files) {
      std::snprintf(name, sizeof name, "surface_%05llu", static_cast<unsigned long long>(output_index));
      write_obj((fs::path(config.out_dir) / (std::string(name) + ".obj")).string(), *mesh);
      write_mesh_ply((fs::path(config.out_dir) / (std::string(name) + ".ply")).string(), *mesh);
    }
    if (config.frame) config.frame(output_index, snap, config.frame_surface ? &*mesh : nullptr);
    ++output_index;
    if (const auto what = find_blow_up(snap, scene)) blow_up(step, t, *what);
  };

  // Emitters release their particles into the unused capacity, the same ones on every backend.
  EmitterSchedule emitters(scene, static_cast<std::uint32_t>(seed_particles(scene).size()));
  backend.emit(emitters.due(0.0));

  // The output at t = 0 needs densities: run the grid and density passes once on the initial
  // state (they change nothing the step depends on) and output the sorted particles.
  backend.run_passes(0, plan.pass_index("density") + 1);
  {
    State s = backend.get_state();
    const std::size_t live = s.step.n_active;
    s.sorted.resize(live), s.density.resize(live), s.pressure.resize(live);
    output({std::move(s.sorted), std::move(s.density), std::move(s.pressure), s.step}, 0, 0.0, 0.0);
  }
  backend.reset_timings();

  // A fixed step advances the clock by the scene's dt in double (the device holds it as a float),
  // so that every backend takes the same number of steps and outputs at the same ones.
  const std::optional<double> fixed_dt = scene.time.dt;
  const std::uint64_t fixed_steps =
      fixed_dt ? static_cast<std::uint64_t>(std::max(1.0, std::ceil(end_time / *fixed_dt - 1e-9))) : 0;
  const auto next_output_after = [&](double t) {
    return scene.output.every * (std::floor(t / scene.output.every + 1e-9) + 1.0);
  };

  const double max_speed = speed_limit(scene);
  double t = 0.0, next_output = scene.output.every, dt = 0.0;
  std::uint64_t step = 0;
  bool last_was_output = true;
  const auto t0 = std::chrono::steady_clock::now();
  const auto more = [&] {
    if (config.steps) return step < *config.steps;
    return fixed_dt ? step < fixed_steps : t < end_time * (1.0 - 1e-9);
  };
  while (more()) {
    if (step > 0) backend.emit(emitters.due(t));
    const StepScalars s = backend.step();
    ++step;
    if (!std::isfinite(s.max_speed) || !std::isfinite(s.max_accel) || !std::isfinite(s.dt) || s.dt <= 0.0 ||
        s.max_speed > max_speed) {
      const Snapshot snap = backend.snapshot();
      output(snap, step, t, s.dt);  // throws naming the particle when one is out of bounds
      // The maxima tripped but no particle is (e.g. a non-finite acceleration or dt): name the
      // fastest one with the step's figures.
      std::size_t fastest = 0;
      for (std::size_t i = 1; i < snap.particles.size(); ++i)
        if (glm::length(snap.particles[i].velocity) > glm::length(snap.particles[fastest].velocity)) fastest = i;
      blow_up(step, t,
              "the step's maximum speed is " + num(s.max_speed) + " m/s (the scene's limit " + num(max_speed) +
                  " m/s), maximum acceleration " + num(s.max_accel) + " m/s^2, dt " + num(s.dt) + " s" +
                  (snap.particles.empty() ? std::string()
                                          : "; the fastest, " + where(snap.particles[fastest]) + ", has speed " +
                                                num(glm::length(snap.particles[fastest].velocity)) + " m/s"));
    }
    dt = fixed_dt ? *fixed_dt : s.dt;
    t = fixed_dt ? static_cast<double>(step) * *fixed_dt : t + dt;
    last_was_output = false;
    if (t >= next_output * (1.0 - 1e-9)) {
      output(backend.snapshot(), step, t, dt);
      last_was_output = true;
      next_output = next_output_after(t);
    }
    if (config.progress) config.progress(step, t, end_time);
  }
  if (!last_was_output) output(backend.snapshot(), step, t, dt);
  summary.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  summary.steps = step;
  summary.simulated_time = t;
  summary.passes = backend.pass_timings();
  if (files) write_summary_json((fs::path(config.out_dir) / "summary.json").string(), summary);
  return summary;
}

}  // namespace fluid
