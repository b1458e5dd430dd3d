#include "fluid/runner.h"

#include "fluid/atomic_file.h"
#include "fluid/policy.h"
#include "fluid/surface.h"

#include <glm/geometric.hpp>

#include <algorithm>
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

// The number NNNNN of an output file "prefix_NNNNN.ext" (particles_, surface_, frame_ with .ply,
// .obj, .vtp, .png), or nothing for any other name.
std::optional<std::uint64_t> output_number(const fs::path& p) {
  const std::string name = p.filename().string(), ext = p.extension().string();
  if (ext != ".ply" && ext != ".obj" && ext != ".vtp" && ext != ".png") return std::nullopt;
  for (const char* prefix : {"particles_", "surface_", "frame_"}) {
    const std::string pre = prefix;
    if (name.rfind(pre, 0) != 0) continue;
    const std::string digits = name.substr(pre.size(), name.size() - pre.size() - ext.size());
    if (digits.empty() || digits.size() > 18 || digits.find_first_not_of("0123456789") != std::string::npos)
      return std::nullopt;
    return std::stoull(digits);
  }
  return std::nullopt;
}

// What an earlier run left in the folder would mix with this run's outputs: a fresh run
// (from = 0) removes every output of ours, the indexes, the checkpoint and any temporary file of
// ours; a resumed one the outputs numbered `from` on, summary.json and the temporary files.
void clear_outputs(const fs::path& dir, std::uint64_t from) {
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    const auto number = output_number(e.path());
    // (NAME.tmp: an older build's temporary files)
    const bool old_tmp =
        e.path().extension() == ".tmp" && (name.rfind("particles_", 0) == 0 || name.rfind("surface_", 0) == 0 ||
                                           name.rfind("frame_", 0) == 0 || name.rfind("summary.json", 0) == 0);
    const bool ours = (number && *number >= from) || name == "summary.json" || is_temp_name(name) || old_tmp ||
                      (from == 0 && (name == "stats.csv" || name == "particles.pvd" || name == "surface.pvd" ||
                                     name == kCheckpointFile));
    if (ours) fs::remove(e.path());
  }
}

std::string numbered(const char* prefix, std::uint64_t index, const char* ext) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%05llu%s", prefix, static_cast<unsigned long long>(index), ext);
  return name;
}

// The ParaView index of outputs 0 .. rows - 1 of one kind (particles or surface).
void write_index(const fs::path& dir, const char* prefix, const std::vector<StatsRow>& rows) {
  std::vector<PvdEntry> entries;
  for (std::size_t i = 0; i < rows.size(); ++i) entries.push_back({rows[i].time, numbered(prefix, i, ".vtp")});
  write_pvd((dir / (std::string(prefix) + ".pvd")).string(), entries);
}

std::vector<PassTiming> merged(std::vector<PassTiming> before, const std::vector<PassTiming>& now) {
  for (const PassTiming& p : now) {
    auto it = std::find_if(before.begin(), before.end(), [&](const PassTiming& b) { return b.name == p.name; });
    if (it == before.end()) before.push_back(p);
    else it->total_ms += p.total_ms, it->runs += p.runs;
  }
  return before;
}

// The steps a run with the scene's fixed time.dt takes to `end_time` (0 with an adaptive step):
// the clock advances by dt in double, so that every backend takes the same number of steps.
std::uint64_t fixed_step_count(const Scene& scene, double end_time) {
  return scene.time.dt ? static_cast<std::uint64_t>(std::max(1.0, std::ceil(end_time / *scene.time.dt - 1e-9))) : 0;
}

// The run's checkpoint in out_dir, checked against the backend and the run's limits.
Checkpoint run_checkpoint(const fs::path& dir, Backend& backend, const RunConfig& config, double end_time) {
  const fs::path path = dir / kCheckpointFile;
  if (!fs::exists(path))
    throw CheckpointError("cannot resume: no checkpoint in " + dir.string() + " (" + kCheckpointFile +
                          "; a run writes one at every output into its output folder)");
  Checkpoint c = read_checkpoint(path.string());
  check_checkpoint(c, backend.plan(), path.string());
  if (!c.has_run)
    throw CheckpointError("cannot resume: checkpoint " + path.string() +
                          " was saved by Simulation::save_checkpoint, not by a run; load it with load_checkpoint");
  if (c.backend != backend.name())
    throw CheckpointError("cannot resume: checkpoint " + path.string() + " was written by the " + c.backend +
                          " backend, this run's is " + backend.name() + " (resume it with --backend " + c.backend +
                          ")");
  const Scene& scene = backend.plan().scene;
  if (config.steps && c.steps > *config.steps)
    throw CheckpointError("cannot resume: checkpoint " + path.string() + " is at step " + std::to_string(c.steps) +
                          ", past the " + std::to_string(*config.steps) + " steps asked for");
  // (a run steps while t < end: its last step may pass the end by up to one dt)
  const std::uint64_t fixed_steps = fixed_step_count(scene, end_time);
  if (!config.steps && (scene.time.dt ? c.steps > fixed_steps : c.time - c.dt > end_time))
    throw CheckpointError("cannot resume: checkpoint " + path.string() + " is at t = " + std::to_string(c.time) +
                          " s, past the run's end at " + std::to_string(end_time) + " s");
  return c;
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
  Clock clock(backend.plan().scene, static_cast<std::uint32_t>(seed_particles(backend.plan().scene).size()));
  return run_simulation(backend, clock, config);
}

RunSummary run_simulation(Backend& backend, Clock& clock, const RunConfig& config) {
  const Plan& plan = backend.plan();
  const Scene& scene = plan.scene;
  const double end_time = config.time.value_or(scene.time.duration);
  const double mass = scene.particle_mass();
  const bool files = !config.out_dir.empty();
  const fs::path dir(config.out_dir);
  if (config.resume && !files) throw std::invalid_argument("run_simulation: resume needs the run's out_dir");

  std::optional<Checkpoint> resumed;
  if (config.resume) {
    resumed = run_checkpoint(dir, backend, config, end_time);
    Clock probe = clock;  // the checkpoint's emitters against the scene's, before any file changes
    try {
      probe.restore(resumed->time, resumed->steps, resumed->dt, resumed->emitted, resumed->particles.size());
    } catch (const std::invalid_argument& e) {
      throw CheckpointError("cannot resume: checkpoint " + (dir / kCheckpointFile).string() + ": " + e.what());
    }
  }
  std::unique_ptr<StatsCsv> csv;
  if (files) {
    fs::create_directories(dir);
    clear_outputs(dir, resumed ? resumed->output_index : 0);
    csv = std::make_unique<StatsCsv>((dir / "stats.csv").string(),
                                     resumed ? resumed->stats_rows : std::vector<StatsRow>{});
    if (resumed && scene.output.particles) write_index(dir, "particles", csv->rows());
    if (resumed && scene.output.surface) write_index(dir, "surface", csv->rows());
  }

  RunSummary summary;
  summary.scene = scene.name;
  summary.backend = backend.name();
  summary.device = backend.device_name();
  summary.particles = plan.n_particles;
  summary.capacity = plan.n_particles;
  if (plan.has_dfsph()) summary.iterations = RunSummary::Iterations{};

  // With the scene's fixed time.dt the run takes fixed_step_count steps, on every backend alike.
  const std::optional<double> fixed_dt = scene.time.dt;
  const std::uint64_t fixed_steps = fixed_step_count(scene, end_time);
  const auto next_output_after = [&](double t) {
    return scene.output.every * (std::floor(t / scene.output.every + 1e-9) + 1.0);
  };

  double next_output = scene.output.every;
  std::uint64_t output_index = 0;
  bool last_was_output = true;
  double wall_before = 0.0;                                 // a resumed run's wall time before it
  std::vector<PassTiming> passes_before;                    // and its pass timings
  std::optional<std::chrono::steady_clock::time_point> t0;  // the stepping loop's start
  const auto wall = [&] {
    return wall_before + (t0 ? std::chrono::duration<double>(std::chrono::steady_clock::now() - *t0).count() : 0.0);
  };

  // The checkpoint after an output: `particles` the backend's state (its order), density,
  // pressure and DFSPH's warm starts theirs (empty at t = 0). An output off the schedule (the run's end between two) is
  // not counted as done: a resumed run writes it again, with its number, if it ends there.
  const auto save_checkpoint = [&](const std::vector<Particle>& particles, const std::vector<double>& density,
                                   const std::vector<double>& pressure, const std::vector<double>& warm,
                                   const StepScalars& scalars, bool scheduled) {
    Checkpoint c;
    c.scene_name = scene.name;
    c.scene_hash = scene_fingerprint(plan);
    c.backend = backend.name();
    c.capacity = plan.n_particles;
    c.particles = particles;
    c.density = density;
    c.pressure = pressure;
    c.dfsph_warm = warm;
    c.step = scalars;
    c.step.n_active = static_cast<std::uint32_t>(particles.size());
    c.time = clock.time();
    c.steps = clock.steps();
    c.emitted = clock.emitted();
    c.has_run = true;
    c.next_output = next_output;
    c.dt = clock.dt();
    c.last_was_output = scheduled;
    c.stats_rows = csv->rows();
    if (!scheduled) c.stats_rows.pop_back();
    c.output_index = c.stats_rows.size();
    for (const StatsRow& r : c.stats_rows) c.max_speed = std::max(c.max_speed, r.max_speed);
    c.nan_count = c.stats_rows.empty() ? 0 : c.stats_rows.back().nan_count;
    c.wall_time = wall();
    c.passes = t0 ? merged(passes_before, backend.pass_timings()) : passes_before;
    write_checkpoint((dir / kCheckpointFile).string(), c);
  };

  // One output: its files (each complete before the next), then the indexes and stats.csv that
  // name it, then the checkpoint; a particle out of bounds stops the run after the files are
  // written (not the checkpoint), so that the outputs show the state that failed.
  // `state` is the backend's particles where they differ from the snapshot's (t = 0: the
  // snapshot's are sorted by cell). `at`: the time and dt its files name, the clock's but for a
  // step that failed (the time before it, the step's own dt).
  struct At {
    double t, dt;
  };
  const auto now = [&] { return At{clock.time(), clock.dt()}; };
  double last_output_time = -1.0;  // of the last output with its checkpoint (RunSummary)
  const auto output = [&](const Snapshot& snap, bool scheduled, At at, const std::vector<Particle>* state = nullptr,
                          bool checkpoint = true) {
    const double t = at.t;
    const StatsRow row =
        compute_stats(snap, mass, clock.steps(), t, at.dt, &plan.terrain, scene.domain.min.y, scene.fluid.rest_density);
    summary.particles = snap.particles.size();
    summary.max_speed = std::max(summary.max_speed, row.max_speed);
    summary.nan_count = row.nan_count;
    if (files && scene.output.particles) {
      write_ply((dir / numbered("particles", output_index, ".ply")).string(), snap);
      write_vtp_particles((dir / numbered("particles", output_index, ".vtp")).string(), snap, t);
    }
    const bool surface_files = files && scene.output.surface;
    std::optional<SurfaceMesh> mesh;
    if (surface_files || (config.frame && config.frame_surface)) mesh = backend.extract_surface();
    if (surface_files) {
      write_obj((dir / numbered("surface", output_index, ".obj")).string(), *mesh);
      write_mesh_ply((dir / numbered("surface", output_index, ".ply")).string(), *mesh);
      write_vtp_surface((dir / numbered("surface", output_index, ".vtp")).string(), *mesh, t);
    }
    if (config.frame) config.frame(output_index, snap, config.frame_surface ? &*mesh : nullptr);
    if (csv) {
      csv->write(row);
      if (scene.output.particles) write_index(dir, "particles", csv->rows());
      if (scene.output.surface) write_index(dir, "surface", csv->rows());
    }
    ++output_index;
    if (const auto what = find_blow_up(snap, scene)) blow_up(clock.steps(), t, *what);
    if (checkpoint) last_output_time = t;
    if (files && config.checkpoints && checkpoint)
      save_checkpoint(state ? *state : snap.particles, state ? std::vector<double>{} : snap.density,
                      state ? std::vector<double>{} : snap.pressure,
                      state ? std::vector<double>{} : backend.warm_starts(), snap.step, scheduled);
  };

  if (resumed) {
    const Checkpoint& c = *resumed;
    backend.set_state(checkpoint_state(c, plan));
    clock.restore(c.time, c.steps, c.dt, c.emitted, c.particles.size());
    next_output = c.next_output;
    output_index = c.output_index;
    last_was_output = c.last_was_output;
    last_output_time = c.time;
    summary.particles = c.particles.size();
    summary.max_speed = c.max_speed;
    summary.nan_count = c.nan_count;
    summary.resumed_from_step = c.steps;
    wall_before = c.wall_time;
    passes_before = c.passes;
  } else {
    clock.emit_due(backend);
    // The output at t = 0 needs densities: run the grid and density passes once on the initial
    // state (they change nothing the step depends on) and output the sorted particles.
    backend.run_passes(0, plan.pass_index("density") + 1);
    State s = backend.get_state();
    const std::size_t live = s.step.n_active;
    s.particles.resize(live), s.sorted.resize(live), s.density.resize(live), s.pressure.resize(live);
    output({std::move(s.sorted), std::move(s.density), std::move(s.pressure), s.step}, true, now(), &s.particles);
  }
  backend.reset_timings();

  const double max_speed = speed_limit(scene);
  t0 = std::chrono::steady_clock::now();
  const auto more = [&] {
    if (config.steps) return clock.steps() < *config.steps;
    return fixed_dt ? clock.steps() < fixed_steps : clock.time() < end_time * (1.0 - 1e-9);
  };
  while (more()) {
    const double t = clock.time();
    const StepScalars s = clock.step(backend);
    if (summary.iterations) summary.iterations->add(s);
    if (!std::isfinite(s.max_speed) || !std::isfinite(s.max_accel) || !std::isfinite(s.dt) || s.dt <= 0.0 ||
        s.max_speed > max_speed) {
      const Snapshot snap = backend.snapshot();
      output(snap, false, {t, s.dt}, nullptr, false);  // throws naming the particle when one is out of bounds
      // The maxima tripped but no particle is (e.g. a non-finite acceleration or dt): name the
      // fastest one with the step's figures.
      std::size_t fastest = 0;
      for (std::size_t i = 1; i < snap.particles.size(); ++i)
        if (glm::length(snap.particles[i].velocity) > glm::length(snap.particles[fastest].velocity)) fastest = i;
      blow_up(clock.steps(), t,
              "the step's maximum speed is " + num(s.max_speed) + " m/s (the scene's limit " + num(max_speed) +
                  " m/s), maximum acceleration " + num(s.max_accel) + " m/s^2, dt " + num(s.dt) + " s" +
                  (snap.particles.empty() ? std::string()
                                          : "; the fastest, " + where(snap.particles[fastest]) + ", has speed " +
                                                num(glm::length(snap.particles[fastest].velocity)) + " m/s"));
    }
    last_was_output = false;
    if (clock.time() >= next_output * (1.0 - 1e-9)) {
      next_output = next_output_after(clock.time());
      output(backend.snapshot(), true, now());
      last_was_output = true;
    }
    if (config.progress) config.progress(clock.steps(), clock.time(), end_time);
    if (config.stop && more() && config.stop()) {
      summary.interrupted = true;
      break;
    }
  }
  if (summary.interrupted) {
    summary.wall_time = wall();
    summary.steps = clock.steps();
    summary.simulated_time = clock.time();
    summary.last_output_time = last_output_time;
    return summary;
  }
  if (!last_was_output) output(backend.snapshot(), false, now());
  summary.wall_time = wall();
  summary.steps = clock.steps();
  summary.simulated_time = clock.time();
  summary.passes = merged(passes_before, backend.pass_timings());
  if (files) write_summary_json((dir / "summary.json").string(), summary);
  return summary;
}

}  // namespace fluid
