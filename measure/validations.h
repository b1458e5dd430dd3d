// validations.h - physical validation against analytic solutions (fluidsim validate): the
// hydrostatic column, the dam break's surge front, the still tank, the sloshing tank's first
// mode. Definitions in
// docs/results.md, "Physical validation".
#pragma once

#include "fluid/backends.h"
#include "fluid/scene.h"
#include "fluid/terrain.h"

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace fluid {

enum class ValidationKind { Hydrostatic, DamBreakFront, StillTank, Sloshing };
// From the scene's name: "hydrostatic*", "dam_break_front*" / "dam_break*", "still_tank*", "sloshing*".
std::optional<ValidationKind> validation_kind_from_name(const std::string& name);

// A target of a validation and its verdict: the figure `figure` within [lo, hi] (NaN fails).
struct ValidationCheck {
  std::string target;  // what is asked, in words, with its source
  std::string figure;  // the report's figure it reads
  double value, lo, hi;
  bool pass() const { return value >= lo && value <= hi; }
};

struct ValidationReport {
  std::string title;
  std::string markdown;  // the report's body (figures measured in this run)
  std::vector<std::string> csv_header;
  std::vector<std::vector<double>> csv_rows;
  std::string gnuplot;  // the plot script's body (data file "validation.csv")
  // Further files written next to validation.csv (name, contents), e.g. the experiment's points.
  std::vector<std::pair<std::string, std::string>> extra_files;
  // The headline figures, by name, for tests and the summary line.
  std::vector<std::pair<std::string, double>> figures;
  double figure(const std::string& name) const;  // throws if absent
  // The validation's targets (docs/results.md, "Physical validation"), each with its verdict.
  std::vector<ValidationCheck> checks;
  bool passed() const;  // every check passes
};

struct ValidationOptions {
  std::string backend = "cpu";
  std::optional<double> time;  // default: the scene's duration
  BackendOptions backend_options;
  // The folder of the published data the validations compare with (the dam break:
  // martin_moyce_1952_n2_2.csv); fluidsim validate: data/ beside the scene file. Empty or
  // without the file: the dam break reports no comparison (its figures NaN).
  std::string data_dir;
};

ValidationReport run_validation(const Scene& scene, ValidationKind kind, const ValidationOptions& options);

// The hydrostatic column's per-output figures (snapshot_slope_min / _max / _worst, the binned
// slope ratio of each output alone) start at this time, or at half the run when it is shorter:
// the column has settled by then, and a weakly compressible one still rings.
inline constexpr double kSnapshotSlopesFrom = 0.5;  // s

// ---- The measures behind the reports (docs/results.md, "Physical validation"), for tests. ----

// Rows of numbers from a data file: '#' starts a comment line, commas or blanks separate values.
// Throws std::runtime_error naming the file when it cannot be read or a row is not numbers.
std::vector<std::vector<double>> read_data_table(const std::string& path);

// The floor under (x, z): the height map's height there or the box's floor, the higher.
double floor_height(const Scene& scene, const HeightField& terrain, double x, double z);
// The lowest floor point under the particles' footprint (their x-z bounding box, grown by half a
// spacing and clipped to the domain, sampled on a 65 x 65 grid and at every particle).
double lowest_floor(const Scene& scene, const HeightField& terrain, const std::vector<Particle>& ps);
// The lift the height-map collision gives a particle it puts back (Plan params' terrain_eps,
// policy.cpp set_terrain_params); 0 without a height map.
double terrain_lift(const HeightField& terrain);

// Particles held on a wall by the collision's projection: within `wall_tol` of one of the box's
// six walls, or, with a height map, at most `terrain_eps` (+ 1e-9 m) above it.
// `box` and `terrain` count each contact, `any` the particles with one or more.
struct OnWall {
  std::size_t box = 0, terrain = 0, any = 0;
};
OnWall count_on_wall(const std::vector<Particle>& ps, const Scene& scene, const HeightField& terrain,
                     double terrain_eps, double wall_tol = 1e-7);

// Potential energy above a base: sum of m g (y - y_base).
double potential_energy(const std::vector<Particle>& ps, double mass, double g, double y_base);

struct BinnedPressure {
  std::vector<double> depth, pressure;  // per non-empty bin: the means of its particles' depth and pressure
  std::vector<std::size_t> count;
  double slope_ratio = std::numeric_limits<double>::quiet_NaN();  // least-squares slope through all bins / (rho0 g)
  double intercept = std::numeric_limits<double>::quiet_NaN();    // of that line, Pa
  double max_rel_error =
      std::numeric_limits<double>::quiet_NaN();  // |p - rho0 g d| / (rho0 g d), bins with d >= min_depth
};
// Bins of width `bin` in depth from 0 (depths < 0 are left out).
BinnedPressure bin_pressure(const std::vector<double>& depth, const std::vector<double>& pressure, double bin,
                            double rho0_g, double min_depth);

struct FrontComparison {
  std::vector<double> T, Z_sph, Z_exp;  // the experimental points the run covers, and the run's Z there
  double max_rel_error = std::numeric_limits<double>::quiet_NaN();  // of |Z_sph - Z_exp| / Z_exp
  double mean_rel_error = std::numeric_limits<double>::quiet_NaN();
};
// The run's Z(T) (T ascending), linearly interpolated at each experimental (T, Z) with T inside
// [T_run.front(), T_run.back()] where the run's Z is below z_stop (short of the far wall).
FrontComparison compare_front(const std::vector<double>& T_run, const std::vector<double>& Z_run,
                              const std::vector<std::pair<double, double>>& data, double z_stop);

// The liquid's height at the back wall x = domain.min.x: the 99th percentile of y among the
// particles within `band` of it, plus half a spacing, above domain.min.y; 0 when none is there.
double wall_column_height(const std::vector<Particle>& ps, const Scene& scene, double band);

// The first sloshing mode of a rectangular tank, linear potential theory (Faltinsen & Timokha 2009,
// "Sloshing", the natural frequencies of a rectangular tank): omega^2 = g k tanh(k H), k = pi / L,
// L the tank's length, H the still depth. Returns the period 2 pi / omega, s.
double sloshing_period(double g, double L, double H);

// The period of an oscillation sampled at times t (ascending) as values y, measured two ways:
// - the crossings of `mean` (linear interpolation between samples; a crossing counts once the
//   signal has gone beyond 20% of its largest excursion on the far side, so that noise near the
//   mean does not add crossings): period = 2 (t_last - t_first) / (crossings - 1);
// - a least-squares fit of a damped sinusoid y = c + e^{-lambda (t - t_0)} (a cos w (t - t_0) +
//   b sin w (t - t_0)) over every sample, t_0 the first (c, a, b linear; w searched within 10%
//   of the crossings' period, or without one of the best undamped sinusoid on a scan, and
//   |lambda| < w / 4): period = 2 pi / w. Fewer than 4 samples: nothing measured (NaN).
struct PeriodEstimate {
  double period_fit = std::numeric_limits<double>::quiet_NaN();
  double period_crossings = std::numeric_limits<double>::quiet_NaN();  // NaN with fewer than 3 crossings
  std::size_t crossings = 0;
  double crossings_span = 0.0;  // t_last - t_first of the crossings, s
  // The fit: y = c + e^{-lambda (t - t0)} (a cos w (t - t0) + b sin w (t - t0)).
  double c = 0.0, a = 0.0, b = 0.0, omega = 0.0, lambda = 0.0, t0 = 0.0;
  double r2 = 0.0;               // of the fit
  double amplitude = 0.0;        // sqrt(a^2 + b^2), the fit's amplitude at t0
  double value(double t) const;  // the fitted curve at t
};
PeriodEstimate measure_period(const std::vector<double>& t, const std::vector<double>& y, double mean);

}  // namespace fluid
