// runner.h - a whole simulation run with its outputs, as fluidsim runs it.
#pragma once

#include "fluid/backend.h"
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
};

// The blow-up check of a snapshot (run at every output and whenever a step's maxima trip): the
// first particle with a non-finite position or velocity, else the fastest if over
// speed_limit(scene), else the one whose density ratio rho / rho_0 is furthest outside
// [min_density_ratio(scene), kMaxDensityRatio] (policy.h); what is wrong with it, naming its id,
// position and the quantity. Nothing when the snapshot is sane.
std::optional<std::string> find_blow_up(const Snapshot& snapshot, const Scene& scene);

// Runs the backend (already holding its initial state) and writes stats.csv, the PLY snapshots
// (when the scene asks for them) and summary.json into out_dir. Throws std::runtime_error when the
// state blows up (find_blow_up, or a non-finite or non-positive dt): "the simulation blew up at step N (t = T s):
// particle I at (x, y, z) has ..."; the outputs written so far stay, the failing state the last.
RunSummary run_simulation(Backend& backend, const RunConfig& config);

}  // namespace fluid
