// runner.h - a whole simulation run with its outputs, as fluidsim runs it.
#pragma once

#include "fluid/backend.h"
#include "fluid/checkpoint.h"
#include "fluid/clock.h"
#include "fluid/outputs.h"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace fluid {

struct RunConfig {
  std::optional<std::uint64_t> steps;  // run exactly this many steps, else until `time`
  std::optional<double> time;          // simulated seconds; default: the scene's time.duration
  std::string out_dir;                 // empty: no files written
  // Called after every step with (steps done, simulated time, end time); for a progress bar.
  std::function<void(std::uint64_t, double, double)> progress;
  // Called at every output, after its files, with the output's number (NNNNN of its files), its
  // snapshot and, when frame_surface is set, the liquid's surface (extracted once for the files
  // and the frame alike; null otherwise). fluidsim --render writes frame_NNNNN.png from it.
  std::function<void(std::uint64_t index, const Snapshot& snapshot, const SurfaceMesh* surface)> frame;
  bool frame_surface = false;
  // With out_dir: a checkpoint (checkpoint.h) at every output, out_dir/kCheckpointFile, replaced
  // atomically after the output's other files, so that the run can be resumed from its last
  // complete output. It costs the write of about 56 B a live particle (1.1 MB and some ms for
  // 20,000) and a sync per output.
  bool checkpoints = true;
  // Continue the run whose outputs are in out_dir from its checkpoint instead of starting
  // afresh: the backend gets the checkpoint's state (its set_state replaces whatever it held),
  // the clock, the emitters and the outputs go on from there, and the outputs numbered from the
  // checkpoint's next output on are written as an uninterrupted run writes them (files of later
  // numbers a killed run left are removed first; stats.csv and the .pvd indexes are rewritten
  // from the checkpoint's rows). `steps` and `time` are the run's totals, as for a fresh run. On
  // the CPU reference the later outputs are byte for byte an uninterrupted run's. Throws
  // CheckpointError when there is no checkpoint in out_dir, it is truncated or corrupt, of
  // another scene (scene_fingerprint) or capacity, written by another backend, or already past
  // `steps` / `time`.
  bool resume = false;
  // Asked after every step (and its output, whose files are complete by then): true stops the run
  // there, with RunSummary::interrupted set and no summary.json (the run is not done); its last
  // output's checkpoint resumes it. fluidsim asks whether SIGINT or SIGTERM has arrived.
  std::function<bool()> stop;
};

// The blow-up check of a snapshot (run at every output and whenever a step's maxima trip): the
// first particle with a non-finite position or velocity, else the fastest if over
// speed_limit(scene), else the one whose density ratio rho / rho_0 is furthest outside
// [min_density_ratio(scene), kMaxDensityRatio] (policy.h); what is wrong with it, naming its id,
// position and the quantity. Nothing when the snapshot is sane.
std::optional<std::string> find_blow_up(const Snapshot& snapshot, const Scene& scene);

// Runs the backend (already holding its initial state, unless config.resume) and writes into
// out_dir, every file atomically (atomic_file.h): stats.csv, per output particles_NNNNN.ply and
// .vtp (output.particles) and surface_NNNNN.obj, .ply and .vtp (output.surface), the ParaView
// indexes particles.pvd and surface.pvd, the checkpoint, and at the end summary.json. Throws std::runtime_error when
// the state blows up (find_blow_up, or a non-finite or non-positive dt): "the simulation blew up at step N (t = T s):
// particle I at (x, y, z) has ..."; the outputs written so far stay, the failing state the last.
// The emitters' schedule is the scene's from the seeded particles on (Clock).
RunSummary run_simulation(Backend& backend, const RunConfig& config);
// The same run on `clock`, which stands at t = 0 (or is restored from the checkpoint with
// config.resume) and at the run's end afterwards: Simulation::run, on the Simulation's own clock.
RunSummary run_simulation(Backend& backend, Clock& clock, const RunConfig& config);

}  // namespace fluid
