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
};

// Runs the backend (already holding its initial state) and writes stats.csv, the PLY snapshots
// (when the scene asks for them) and summary.json into out_dir. Throws std::runtime_error when the
// state blows up (non-finite or non-positive dt); the outputs written so far stay.
RunSummary run_simulation(Backend& backend, const RunConfig& config);

}  // namespace fluid
