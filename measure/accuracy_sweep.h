// accuracy_sweep.h - error against a converged reference (fluidsim accuracy): the scene on other
// solvers, spacings, steps and surface cells, each run against the CPU reference. Definitions in
// docs/results.md, "Error against run time".
#pragma once

#include "fluid/backends.h"
#include "fluid/scene.h"
#include "metrics.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fluid {

struct AccuracyOptions {
  std::vector<std::string> backends{"cpu"};
  std::vector<Solver> solvers;   // empty: the scene's fluid.solver
  std::vector<double> spacings;  // empty: the scene's
  std::vector<double> dt_factors{0.4, 0.2};
  std::vector<double> cell_ratios;  // empty: the scene's surface.cell_ratio
  double time = 0.2;                // simulated seconds of every run
  // The reference, always on the CPU: by default spacing = min(spacings) / 2, dt factor =
  // min(dt_factors) / 2, cell ratio = min(cell_ratios), the scene's solver.
  std::optional<double> ref_spacing, ref_dt_factor, ref_cell_ratio;
  std::optional<Solver> ref_solver;
  BackendOptions backend_options;
  bool verbose = false;  // one line per run on stderr
};

struct AccuracyRow {
  std::string backend;
  Solver solver = Solver::Wcsph;
  double spacing = 0.0, dt_factor = 0.0, dt = 0.0, cell_ratio = 0.0;
  std::uint64_t particles = 0, steps = 0;
  double simulated = 0.0;       // s
  double wall_per_sim_s = 0.0;  // wall-clock seconds per simulated second (the stepping loop)
  double gpu_per_sim_s = 0.0;   // sum of the passes' times per simulated second (GPU timestamps; CPU: wall)
  DensityError density;
  double surface_distance = 0.0;       // m, symmetric mean vertex-to-mesh distance to the reference's surface
  double com_error = 0.0;              // m, |centre of mass - reference's|
  std::optional<double> position_rms;  // m, by id, only at the reference's spacing
  // Over the run: the largest of the same at every output (output k against the reference's k).
  double com_error_max = 0.0;
  std::optional<double> position_rms_max;
  bool failed = false;
  std::string error;  // why it failed (blow-up, no device)
};

struct AccuracyResult {
  std::string scene;
  AccuracyRow reference;  // its errors are against itself (0)
  std::vector<AccuracyRow> rows;
};

// The fixed step of a dt factor f is f x step_bound. WCSPH: min(h / c_s, sqrt(h / |g|),
// kViscLambda h^2 rho_0 / mu, kDtMax), the adaptive step's bounds at rest with lambda = 1. DFSPH:
// dt_bounds (policy.h), whose force bound sqrt(eta l / |g|) is the adaptive step's at rest.
double step_bound(const Scene& scene);
// The scene on a solver at another spacing (blocks and domain unchanged), with a fixed step and
// cell ratio, no file outputs.
Scene accuracy_variant(const Scene& scene, Solver solver, double spacing, double dt_factor, double cell_ratio);

AccuracyResult run_accuracy(const Scene& scene, const AccuracyOptions& options);

}  // namespace fluid
