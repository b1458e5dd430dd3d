#include "runner.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>

namespace fluid {

namespace fs = std::filesystem;

RunSummary run_simulation(Backend& backend, const RunConfig& config) {
  const Plan& plan = backend.plan();
  const Scene& scene = plan.scene;
  const double end_time = config.time.value_or(scene.time.duration);
  const double mass = scene.particle_mass();

  std::unique_ptr<StatsCsv> csv;
  const bool files = !config.out_dir.empty();
  if (files) {
    fs::create_directories(config.out_dir);
    // Snapshots of an earlier run in the same folder would mix with this one's.
    for (const auto& e : fs::directory_iterator(config.out_dir))
      if (e.path().extension() == ".ply" && e.path().filename().string().rfind("particles_", 0) == 0)
        fs::remove(e.path());
    csv = std::make_unique<StatsCsv>((fs::path(config.out_dir) / "stats.csv").string());
  }

  RunSummary summary;
  summary.scene = scene.name;
  summary.backend = backend.name();
  summary.device = backend.device_name();
  summary.particles = plan.n_particles;

  std::uint64_t output_index = 0;
  const auto output = [&](const Snapshot& snap, std::uint64_t step, double t, double dt) {
    const StatsRow row = compute_stats(snap, mass, step, t, dt);
    summary.max_speed = std::max(summary.max_speed, row.max_speed);
    summary.nan_count = row.nan_count;
    if (csv) csv->write(row);
    if (files && scene.output.particles) {
      char name[64];
      std::snprintf(name, sizeof name, "particles_%05llu.ply", static_cast<unsigned long long>(output_index));
      write_ply((fs::path(config.out_dir) / name).string(), snap);
    }
    ++output_index;
  };

  // The output at t = 0 needs densities: run the grid and density passes once on the initial
  // state (they change nothing the step depends on) and output the sorted particles.
  backend.run_passes(0, plan.pass_index("density") + 1);
  {
    State s = backend.get_state();
    output({std::move(s.sorted), std::move(s.density), std::move(s.pressure), s.step}, 0, 0.0, 0.0);
  }
  backend.reset_timings();

  double t = 0.0, next_output = scene.output.every, dt = 0.0;
  std::uint64_t step = 0;
  bool last_was_output = true;
  const auto t0 = std::chrono::steady_clock::now();
  const auto more = [&] { return config.steps ? step < *config.steps : t < end_time - 1e-12; };
  while (more()) {
    dt = backend.step();
    ++step;
    if (!std::isfinite(dt) || dt <= 0.0) {
      Snapshot snap = backend.snapshot();
      output(snap, step, t, dt);
      throw std::runtime_error("the simulation blew up at step " + std::to_string(step) + " (t = " +
                               std::to_string(t) + " s): the time step became " + std::to_string(dt) +
                               " s; " + std::to_string(summary.nan_count) +
                               " particles have non-finite state. Lower fluid.stiffness or time.dt/time.cfl");
    }
    t += dt;
    last_was_output = false;
    if (t >= next_output - 1e-12) {
      output(backend.snapshot(), step, t, dt);
      last_was_output = true;
      if (summary.nan_count > 0)
        throw std::runtime_error("the simulation blew up by step " + std::to_string(step) + " (t = " +
                                 std::to_string(t) + " s): " + std::to_string(summary.nan_count) +
                                 " particles have a non-finite position or velocity. Lower fluid.stiffness "
                                 "or time.dt/time.cfl");
      while (next_output <= t + 1e-12) next_output += scene.output.every;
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
