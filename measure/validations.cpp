#include "validations.h"

#include "fluid/interop.h"
#include "fluid/policy.h"
#include "fluid/terrain.h"
#include "metrics.h"
#include "run_scene.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace fluid {

std::optional<ValidationKind> validation_kind_from_name(const std::string& name) {
  if (name.rfind("hydrostatic", 0) == 0) return ValidationKind::Hydrostatic;
  if (name.rfind("dam_break", 0) == 0) return ValidationKind::DamBreakFront;
  if (name.rfind("still_tank", 0) == 0) return ValidationKind::StillTank;
  if (name.rfind("sloshing", 0) == 0) return ValidationKind::Sloshing;
  return std::nullopt;
}

double ValidationReport::figure(const std::string& name) const {
  for (const auto& [n, v] : figures)
    if (n == name) return v;
  throw std::out_of_range("no figure " + name);
}

bool ValidationReport::passed() const {
  for (const ValidationCheck& c : checks)
    if (!c.pass()) return false;
  return true;
}

namespace {

// The targets each validation is held to (docs/results.md, "Physical validation"; the solver
// issue's for the hydrostatic snapshots and the still tank's energy).
std::vector<ValidationCheck> checks_of(ValidationKind kind, const ValidationReport& rep) {
  const auto check = [&](std::string target, const char* figure, double lo, double hi) {
    return ValidationCheck{std::move(target), figure, rep.figure(figure), lo, hi};
  };
  switch (kind) {
    case ValidationKind::Hydrostatic:
      return {check("pressure slope / rho0 g, binned, pooled over the last quarter: within 1%", "binned_slope_ratio",
                    0.99, 1.01),
              check("each output's binned slope from 0.5 s: within 1% of rho0 g (|ratio - 1|)", "snapshot_slope_worst",
                    0.0, 0.01),
              check("particles held on a wall at the end: none", "on_wall", 0.0, 0.0)};
    case ValidationKind::DamBreakFront:
      return {check("front Z = x/a against Martin & Moyce (1952): max relative error at most 5%",
                    "front_Z_max_rel_error", 0.0, 0.05)};
    case ValidationKind::StillTank:
      return {check("kinetic energy at the end / the column's potential energy: below 1e-4", "ke_over_pe", 0.0, 1e-4),
              check("particles held on a wall at the end: none", "on_wall", 0.0, 0.0)};
    case ValidationKind::Sloshing:
      return {check("first-mode period against linear theory (Faltinsen & Timokha 2009): within 1%", "period_error",
                    -0.01, 0.01)};
  }
  return {};
}

struct LineFit {
  double slope = 0.0, intercept = 0.0, r2 = 0.0;
};
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  LineFit f;
  const double n = static_cast<double>(x.size());
  if (x.size() < 2) return f;
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i], syy += y[i] * y[i];
  const double vx = sxx - sx * sx / n, vy = syy - sy * sy / n, cxy = sxy - sx * sy / n;
  f.slope = vx > 0 ? cxy / vx : 0.0;
  f.intercept = (sy - f.slope * sx) / n;
  f.r2 = (vx > 0 && vy > 0) ? cxy * cxy / (vx * vy) : 0.0;
  return f;
}

double kinetic_energy(const Snapshot& s, double mass) {
  double ke = 0.0;
  for (const auto& p : s.particles) ke += 0.5 * mass * glm::dot(p.velocity, p.velocity);
  return ke;
}

}  // namespace

std::vector<std::vector<double>> read_data_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read the data file " + path);
  std::vector<std::vector<double>> rows;
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    for (char& c : line)
      if (c == ',' || c == ';' || c == '\t' || c == '\r') c = ' ';
    std::istringstream ls(line);
    std::vector<double> row;
    std::string word;
    while (ls >> word) {
      std::size_t used = 0;
      double v = 0.0;
      try {
        v = std::stod(word, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != word.size()) throw std::runtime_error(path + ":" + std::to_string(n) + ": not a number: " + word);
      row.push_back(v);
    }
    if (!row.empty()) rows.push_back(std::move(row));
  }
  return rows;
}

double floor_height(const Scene& scene, const HeightField& terrain, double x, double z) {
  const double box = scene.domain.min.y;
  return terrain.empty() ? box : std::max(box, sample_height(terrain, x, z));
}

double lowest_floor(const Scene& scene, const HeightField& terrain, const std::vector<Particle>& ps) {
  if (terrain.empty() || ps.empty()) return scene.domain.min.y;
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(std::numeric_limits<double>::lowest());
  double y = std::numeric_limits<double>::max();
  for (const auto& p : ps) {
    lo = glm::min(lo, p.position), hi = glm::max(hi, p.position);
    y = std::min(y, floor_height(scene, terrain, p.position.x, p.position.z));
  }
  const double half = 0.5 * scene.fluid.spacing;
  const double x0 = std::max(scene.domain.min.x, lo.x - half), x1 = std::min(scene.domain.max.x, hi.x + half);
  const double z0 = std::max(scene.domain.min.z, lo.z - half), z1 = std::min(scene.domain.max.z, hi.z + half);
  constexpr int n = 64;
  for (int k = 0; k <= n; ++k)
    for (int i = 0; i <= n; ++i)
      y = std::min(y, floor_height(scene, terrain, x0 + (x1 - x0) * i / n, z0 + (z1 - z0) * k / n));
  return y;
}

double terrain_lift(const HeightField& terrain) {
  if (terrain.empty()) return 0.0;
  gpu::SimParams p{};
  set_terrain_params(p, terrain);
  return static_cast<double>(p.terrain_eps);
}

OnWall count_on_wall(const std::vector<Particle>& ps, const Scene& scene, const HeightField& terrain,
                     double terrain_eps, double wall_tol) {
  OnWall n;
  for (const auto& p : ps) {
    const glm::dvec3 lo = p.position - scene.domain.min, hi = scene.domain.max - p.position;
    const bool box = std::min({lo.x, lo.y, lo.z, hi.x, hi.y, hi.z}) <= wall_tol;
    const bool ground =
        !terrain.empty() && p.position.y - sample_height(terrain, p.position.x, p.position.z) <= terrain_eps + 1e-9;
    n.box += box ? 1 : 0, n.terrain += ground ? 1 : 0, n.any += (box || ground) ? 1 : 0;
  }
  return n;
}

double potential_energy(const std::vector<Particle>& ps, double mass, double g, double y_base) {
  double pe = 0.0;
  for (const auto& p : ps) pe += mass * g * (p.position.y - y_base);
  return pe;
}

BinnedPressure bin_pressure(const std::vector<double>& depth, const std::vector<double>& pressure, double bin,
                            double rho0_g, double min_depth) {
  BinnedPressure b;
  struct Sum {
    double d = 0.0, p = 0.0;
    std::size_t n = 0;
  };
  std::map<long long, Sum> sums;
  for (std::size_t i = 0; i < depth.size() && i < pressure.size(); ++i) {
    if (!(depth[i] >= 0.0)) continue;
    Sum& s = sums[static_cast<long long>(std::floor(depth[i] / bin))];
    s.d += depth[i], s.p += pressure[i], ++s.n;
  }
  double max_rel = 0.0;
  bool any = false;
  for (const auto& [k, s] : sums) {
    const double d = s.d / static_cast<double>(s.n), p = s.p / static_cast<double>(s.n);
    b.depth.push_back(d), b.pressure.push_back(p), b.count.push_back(s.n);
    if (d >= min_depth && d > 0.0) max_rel = std::max(max_rel, std::abs(p - rho0_g * d) / (rho0_g * d)), any = true;
  }
  if (any) b.max_rel_error = max_rel;
  if (b.depth.size() >= 2) {
    const LineFit f = fit_line(b.depth, b.pressure);
    b.slope_ratio = f.slope / rho0_g;
    b.intercept = f.intercept;
  }
  return b;
}

FrontComparison compare_front(const std::vector<double>& T_run, const std::vector<double>& Z_run,
                              const std::vector<std::pair<double, double>>& data, double z_stop) {
  FrontComparison c;
  const std::size_t n = std::min(T_run.size(), Z_run.size());
  if (n < 2) return c;
  double sum = 0.0, mx = 0.0;
  for (const auto& [T, Z] : data) {
    if (T < T_run.front() || T > T_run[n - 1]) continue;
    std::size_t j = 1;
    while (j + 1 < n && T_run[j] < T) ++j;
    const double t0 = T_run[j - 1], t1 = T_run[j];
    const double w = t1 > t0 ? (T - t0) / (t1 - t0) : 0.0;
    const double z = Z_run[j - 1] + w * (Z_run[j] - Z_run[j - 1]);
    if (!(z < z_stop)) continue;
    const double e = std::abs(z - Z) / Z;
    c.T.push_back(T), c.Z_sph.push_back(z), c.Z_exp.push_back(Z);
    sum += e, mx = std::max(mx, e);
  }
  if (!c.T.empty()) c.max_rel_error = mx, c.mean_rel_error = sum / static_cast<double>(c.T.size());
  return c;
}

double wall_column_height(const std::vector<Particle>& ps, const Scene& scene, double band) {
  std::vector<double> y;
  for (const auto& p : ps)
    if (p.position.x - scene.domain.min.x <= band) y.push_back(p.position.y);
  if (y.empty()) return 0.0;
  return quantile(std::move(y), 0.99) + 0.5 * scene.fluid.spacing - scene.domain.min.y;
}

double sloshing_period(double g, double L, double H) {
  const double k = std::numbers::pi / L;
  return 2.0 * std::numbers::pi / std::sqrt(g * k * std::tanh(k * H));
}

double PeriodEstimate::value(double t) const {
  const double s = t - t0;
  return c + std::exp(-lambda * s) * (a * std::cos(omega * s) + b * std::sin(omega * s));
}

namespace {

// For a fixed w and lambda, the least-squares c, a, b of y = c + e^{-lambda s} (a cos ws + b sin ws),
// s = t - t0; returns the sum of squared residuals.
double fit_damped_sine(const std::vector<double>& t, const std::vector<double>& y, PeriodEstimate& e) {
  double m[3][4] = {};
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double s = t[i] - e.t0, d = std::exp(-e.lambda * s);
    const double phi[3] = {1.0, d * std::cos(e.omega * s), d * std::sin(e.omega * s)};
    for (int r = 0; r < 3; ++r) {
      for (int q = 0; q < 3; ++q) m[r][q] += phi[r] * phi[q];
      m[r][3] += phi[r] * y[i];
    }
  }
  // Gaussian elimination with partial pivoting on the 3 x 3 normal equations.
  for (int col = 0; col < 3; ++col) {
    int piv = col;
    for (int r = col + 1; r < 3; ++r)
      if (std::abs(m[r][col]) > std::abs(m[piv][col])) piv = r;
    for (int q = 0; q < 4; ++q) std::swap(m[col][q], m[piv][q]);
    if (m[col][col] == 0.0) return std::numeric_limits<double>::infinity();
    for (int r = col + 1; r < 3; ++r) {
      const double f = m[r][col] / m[col][col];
      for (int q = col; q < 4; ++q) m[r][q] -= f * m[col][q];
    }
  }
  double x[3];
  for (int r = 2; r >= 0; --r) {
    double v = m[r][3];
    for (int q = r + 1; q < 3; ++q) v -= m[r][q] * x[q];
    x[r] = v / m[r][r];
  }
  e.c = x[0], e.a = x[1], e.b = x[2];
  double ssr = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double r = y[i] - e.value(t[i]);
    ssr += r * r;
  }
  return ssr;
}

// The minimum of f over [lo, hi] by golden-section search (f unimodal there).
template <class F>
double golden_min(F f, double lo, double hi, int iterations = 80) {
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo), f1 = f(x1), f2 = f(x2);
  for (int i = 0; i < iterations; ++i) {
    if (f1 < f2) hi = x2, x2 = x1, f2 = f1, x1 = hi - r * (hi - lo), f1 = f(x1);
    else lo = x1, x1 = x2, f1 = f2, x2 = lo + r * (hi - lo), f2 = f(x2);
  }
  return 0.5 * (lo + hi);
}

}  // namespace

PeriodEstimate measure_period(const std::vector<double>& t, const std::vector<double>& y, double mean) {
  PeriodEstimate e;
  const std::size_t n = std::min(t.size(), y.size());
  if (n < 4) return e;
  const std::vector<double> ts(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(n)),
      ys(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(n));
  // Crossings of the mean, each counted once the signal has reached 20% of its largest excursion
  // on the far side (the last crossing before that sample).
  double peak = 0.0;
  for (double v : ys) peak = std::max(peak, std::abs(v - mean));
  const double threshold = 0.2 * peak;
  std::vector<double> cross;
  int side = 0;
  double last = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < n; ++i) {
    const double d = ys[i] - mean;
    if (i > 0) {
      const double d0 = ys[i - 1] - mean;
      if ((d0 < 0.0) != (d < 0.0)) last = ts[i - 1] + (ts[i] - ts[i - 1]) * d0 / (d0 - d);
    }
    if (peak > 0.0 && std::abs(d) >= threshold) {
      const int s = d > 0.0 ? 1 : -1;
      if (side != 0 && s != side && !std::isnan(last)) cross.push_back(last);
      side = s;
    }
  }
  e.crossings = cross.size();
  if (cross.size() >= 2) e.crossings_span = cross.back() - cross.front();
  if (cross.size() >= 3) e.period_crossings = 2.0 * e.crossings_span / static_cast<double>(cross.size() - 1);
  // The fit, from the crossings' period, or without one from the best undamped sinusoid on a
  // scan from half a period over the record to the sampling's Nyquist period.
  e.t0 = ts.front();
  const double span = ts.back() - ts.front();
  if (!(span > 0.0)) return e;
  const auto ssr = [&](double w, double lam) {
    PeriodEstimate f = e;
    f.omega = w, f.lambda = lam;
    return fit_damped_sine(ts, ys, f);
  };
  double w = 0.0;
  if (std::isfinite(e.period_crossings) && e.period_crossings > 0.0) {
    w = 2.0 * std::numbers::pi / e.period_crossings;
  } else {
    const double w_lo = std::numbers::pi / span, w_hi = std::numbers::pi * static_cast<double>(n - 1) / span;
    double best = std::numeric_limits<double>::infinity();
    constexpr int kScan = 4000;
    for (int i = 0; i <= kScan; ++i) {
      const double wi = w_lo + (w_hi - w_lo) * i / kScan, s = ssr(wi, 0.0);
      if (s < best) best = s, w = wi;
    }
  }
  // Alternating golden-section searches: w within 10% of the start (the main lobe of the residual
  // is about 2 pi / span wide), lambda within |lambda| < w / 4.
  double lam = 0.0;
  const double w_start = w;
  for (int round = 0; round < 12; ++round) {
    w = golden_min([&](double x) { return ssr(x, lam); }, 0.9 * w_start, 1.1 * w_start);
    lam = golden_min([&](double x) { return ssr(w, x); }, -0.25 * w_start, 0.25 * w_start);
  }
  e.omega = w, e.lambda = lam;
  const double res = fit_damped_sine(ts, ys, e);
  double ym = 0.0, tot = 0.0;
  for (double v : ys) ym += v;
  ym /= static_cast<double>(n);
  for (double v : ys) tot += (v - ym) * (v - ym);
  e.r2 = tot > 0.0 ? 1.0 - res / tot : 0.0;
  e.amplitude = std::hypot(e.a, e.b);
  e.period_fit = 2.0 * std::numbers::pi / w;
  return e;
}

namespace {

ValidationReport hydrostatic(const Scene& scene, const ValidationOptions& o) {
  const double g = glm::length(scene.gravity), rho0 = scene.fluid.rest_density, sp = scene.fluid.spacing, h = scene.h();
  const double end = o.time.value_or(scene.time.duration);
  const HeightField terrain = build_height_field(scene);
  const double eps = terrain_lift(terrain);
  const auto seeded = seed_particles(scene);
  const double mass = scene.particle_mass();
  // The column's base: the lowest floor point under it (the box floor, or the height map's).
  const double y_base = lowest_floor(scene, terrain, seeded);
  const double top0 = free_surface_height(seeded, sp);
  const double height0 = top0 - y_base;
  const double pe0 = potential_energy(seeded, mass, g, y_base);
  std::vector<std::pair<double, double>> series;  // (top, KE) per output
  // Depth d below the (horizontal) free surface, measured vertically; fit p against d below the
  // top 2h (the surface layers' density deficit); the interior fit also leaves out the particles
  // within 2h (vertically) of the floor under them. The profile pools the outputs of the run's
  // last quarter (each against its own free surface): a column still ringing at its acoustic
  // mode (period 4H / c_s) would bias a single snapshot's pressure.
  const double t_avg = 0.75 * end;
  // And each output's own binned slope from kSnapshotSlopesFrom on (a column at rest has it
  // within 1% in every snapshot, not only on average).
  const double t_snap = std::min(kSnapshotSlopesFrom, 0.5 * end);
  std::vector<double> d, p, d_in, p_in, d_all, p_all;
  std::vector<std::pair<double, double>> snapshot_slopes;  // (t, binned slope ratio)
  std::size_t pooled = 0;
  std::uint64_t k = 0;
  const RunResult r = run_scene(scene, o.backend, o.backend_options, end, [&](const Snapshot& s) {
    const double t = std::min(static_cast<double>(k++) * scene.output.every, end);
    const double top = free_surface_height(s.particles, sp);
    series.emplace_back(top, kinetic_energy(s, mass));
    if (t < t_snap - 1e-9) return;  // t_snap <= t_avg: the pooled outputs are among these
    std::vector<double> ds, ps;     // this output's (depth, pressure) of the particles below the top
    for (std::size_t i = 0; i < s.particles.size(); ++i) {
      const double depth = top - s.particles[i].position.y;
      if (depth >= 0.0) ds.push_back(depth), ps.push_back(s.pressure[i]);
    }
    snapshot_slopes.emplace_back(t, bin_pressure(ds, ps, sp, rho0 * g, 2.0 * h).slope_ratio);
    if (t < t_avg - 1e-9) return;
    ++pooled;
    d_all.insert(d_all.end(), ds.begin(), ds.end());
    p_all.insert(p_all.end(), ps.begin(), ps.end());
    for (std::size_t i = 0; i < s.particles.size(); ++i) {
      const glm::dvec3 x = s.particles[i].position;
      const double depth = top - x.y;
      if (depth < 0.0) continue;
      if (depth >= 2.0 * h) d.push_back(depth), p.push_back(s.pressure[i]);
      if (depth >= 2.0 * h && x.y - floor_height(scene, terrain, x.x, x.z) >= 2.0 * h)
        d_in.push_back(depth), p_in.push_back(s.pressure[i]);
    }
  });
  const Snapshot& s = r.last;
  const double top = free_surface_height(s.particles, sp);
  const LineFit fit = fit_line(d, p);
  const double ratio = fit.slope / (rho0 * g);
  // The layers on the floor carry the walls' share on top of the column's weight; the interior
  // fit leaves them out.
  const LineFit fit_in = fit_line(d_in, p_in);
  const double ratio_in = fit_in.slope / (rho0 * g);
  // Bins of one spacing in depth over all depths, floor layers included.
  const BinnedPressure bins = bin_pressure(d_all, p_all, sp, rho0 * g, 2.0 * h);
  const OnWall on_wall = count_on_wall(s.particles, scene, terrain, eps);
  const double ke_end = kinetic_energy(s, mass);
  const double ke_over_pe = pe0 > 0.0 ? ke_end / pe0 : std::numeric_limits<double>::quiet_NaN();
  ValidationReport rep;
  rep.title = "Hydrostatic column: " + scene.name;
  rep.csv_header = {"depth_m", "mean_pressure_pa", "rho0_g_d_pa", "particles"};
  for (std::size_t b = 0; b < bins.depth.size(); ++b)
    rep.csv_rows.push_back(
        {bins.depth[b], bins.pressure[b], rho0 * g * bins.depth[b], static_cast<double>(bins.count[b])});
  const double settle = (top - top0) / height0;
  double ke_max = 0.0;
  for (const auto& e : series) ke_max = std::max(ke_max, e.second);
  // NaN (an output without bins) counts as the worst.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double snap_min = std::numeric_limits<double>::infinity(), snap_max = -snap_min, snap_worst = 0.0;
  for (const auto& [t, ratio_t] : snapshot_slopes) {
    if (!std::isfinite(ratio_t)) {
      snap_worst = nan;
      continue;
    }
    snap_min = std::min(snap_min, ratio_t), snap_max = std::max(snap_max, ratio_t);
    if (!std::isnan(snap_worst)) snap_worst = std::max(snap_worst, std::abs(ratio_t - 1.0));
  }
  if (snapshot_slopes.empty()) snap_min = snap_max = snap_worst = nan;
  rep.figures = {{"slope_ratio", ratio},
                 {"r2", fit.r2},
                 {"interior_slope_ratio", ratio_in},
                 {"interior_r2", fit_in.r2},
                 {"max_rel_error", bins.max_rel_error},
                 {"binned_slope_ratio", bins.slope_ratio},
                 {"on_wall", static_cast<double>(on_wall.any)},
                 {"on_box_wall", static_cast<double>(on_wall.box)},
                 {"on_terrain", static_cast<double>(on_wall.terrain)},
                 {"ke_over_pe", ke_over_pe},
                 {"pe_column", pe0},
                 {"y_base", y_base},
                 {"settle_rel", settle},
                 {"ke_end", ke_end},
                 {"ke_max", ke_max},
                 {"pooled_outputs", static_cast<double>(pooled)},
                 {"snapshot_slope_min", snap_min},
                 {"snapshot_slope_max", snap_max},
                 {"snapshot_slope_worst", snap_worst},
                 {"snapshot_outputs", static_cast<double>(snapshot_slopes.size())}};
  std::ostringstream md;
  md << "Column of " << s.particles.size() << " particles, initial height " << fmt("%.4f", height0)
     << " m above its base y_base = " << fmt("%.4f", y_base) << " m, k = " << scene.fluid.stiffness
     << ", mu = " << scene.fluid.viscosity << ", " << r.summary.steps
     << " steps to t = " << fmt("%.3f", r.summary.simulated_time) << " s on " << r.summary.backend << ".\n\n";
  if (!terrain.empty())
    md << "Over a height map (" << terrain.nx << " x " << terrain.nz << " texels, heights "
       << fmt("%.4f", *std::min_element(terrain.height.begin(), terrain.height.end())) << " to "
       << fmt("%.4f", *std::max_element(terrain.height.begin(), terrain.height.end()))
       << " m); the collision's lift terrain_eps = " << fmt("%.3g", eps) << " m.\n\n";
  md << "Depth d: measured vertically below the free surface (the 99th percentile of y plus half a spacing), "
        "in each of the "
     << pooled << " outputs from t = " << fmt("%.3f", t_avg)
     << " s on, pooled (the run's last quarter: a time average over the column's acoustic ringing). "
        "Particles' pressure fitted linearly against d for d >= 2h = "
     << fmt("%.3g", 2 * h) << " m (" << d.size()
     << " particle samples). Binned: the means of d and p over bins of one spacing in depth, all depths (floor layers "
        "included); a least-squares line through the bin means ("
     << bins.depth.size() << " bins). On a wall: particles within 1e-7 m of a box wall"
     << (terrain.empty() ? "" : " or at most terrain_eps above the height map")
     << " at the end, where the collision's projection puts them. PE: sum of m g (y - y_base) over the seeded "
        "column, y_base the lowest floor point under it.\n\n"
     << "| figure | value |\n|---|---:|\n"
     << "| fitted slope dp/dd | " << fmt("%.1f", fit.slope) << " Pa/m |\n"
     << "| rho_0 g | " << fmt("%.1f", rho0 * g) << " Pa/m |\n"
     << "| slope ratio | " << fmt("%.4f", ratio) << " |\n"
     << "| intercept | " << fmt("%.1f", fit.intercept) << " Pa |\n"
     << "| R^2 | " << fmt("%.4f", fit.r2) << " |\n"
     << "| interior (2h above the floor too, " << d_in.size() << " particles): slope ratio, R^2 | "
     << fmt("%.4f", ratio_in) << ", " << fmt("%.4f", fit_in.r2) << " |\n"
     << "| bin means, all depths: slope ratio (intercept) | " << fmt("%.4f", bins.slope_ratio) << " ("
     << fmt("%.1f", bins.intercept) << " Pa) |\n"
     << "| max relative error of the bin means against rho_0 g d (d >= 2h) | " << fmt("%.4f", bins.max_rel_error)
     << " |\n"
     << "| each output's own binned slope ratio from t = " << fmt("%.2f", t_snap) << " s (" << snapshot_slopes.size()
     << " outputs): min / max | " << fmt("%.4f", snap_min) << " / " << fmt("%.4f", snap_max) << " |\n"
     << "| particles on a wall at the end: any / a box wall / the height map | " << on_wall.any << " / " << on_wall.box
     << " / " << on_wall.terrain << " |\n"
     << "| free surface at t = 0 / end | " << fmt("%.4f", top0) << " / " << fmt("%.4f", top) << " m |\n"
     << "| settling (height change / initial height) | " << fmt("%.4f", settle) << " |\n"
     << "| kinetic energy: max / at the end | " << fmt("%.3g", ke_max) << " / " << fmt("%.3g", ke_end) << " J |\n"
     << "| column's potential energy PE | " << fmt("%.4g", pe0) << " J |\n"
     << "| kinetic energy at the end / PE | " << fmt("%.3g", ke_over_pe) << " |\n";
  rep.markdown = md.str();
  std::ostringstream per_output;
  per_output << "# t_s,binned_slope_ratio\n";
  for (const auto& [t, ratio_t] : snapshot_slopes) per_output << fmt("%.4f", t) << "," << fmt("%.6f", ratio_t) << "\n";
  rep.extra_files.emplace_back("snapshot_slopes.csv", per_output.str());
  rep.gnuplot =
      "set xlabel 'depth below the free surface (m)'\nset ylabel 'pressure (Pa)'\nset key top left\n"
      "fit_p(x) = " +
      fmt("%.10g", std::isfinite(bins.intercept) ? bins.intercept : 0.0) + " + " +
      fmt("%.10g", std::isfinite(bins.slope_ratio) ? bins.slope_ratio * rho0 * g : 0.0) +
      " * x\n"
      "plot 'validation.csv' using 1:2 with points pt 7 title 'SPH, mean per depth bin', "
      "'' using 1:3 with lines lw 2 title 'rho_0 g d', "
      "fit_p(x) with lines dt 2 title 'least squares through the bin means'\n";
  return rep;
}

// The a = 2.25 in series of the published data (the larger column), as (T, Z); empty without it.
std::vector<std::pair<double, double>> front_data(const std::vector<std::vector<double>>& table) {
  double a_max = -1.0;
  for (const auto& row : table)
    if (row.size() >= 3) a_max = std::max(a_max, row[2]);
  std::vector<std::pair<double, double>> out;
  for (const auto& row : table)
    if (row.size() >= 2 && (row.size() < 3 || row[2] == a_max)) out.emplace_back(row[0], row[1]);
  std::sort(out.begin(), out.end());
  return out;
}

// Martin & Moyce's column was released by removing a diaphragm, which takes time; a simulation
// starts at once. Lethe's benchmark of this experiment (examples/multiphysics/dam-break,
// dam-break-2d.py, "time_correction = 0.175") shifts the simulated T = t sqrt(2g/a) by this much
// before comparing. Reported beside the plain comparison, never instead of it.
constexpr double kReleaseShiftT = 0.175;

// The rows of a (T, Z, series) table whose third column is `series`, as (T, Z) sorted by T.
std::vector<std::pair<double, double>> data_series(const std::vector<std::vector<double>>& table, double series) {
  std::vector<std::pair<double, double>> out;
  for (const auto& row : table)
    if (row.size() >= 3 && row[2] == series) out.emplace_back(row[0], row[1]);
  std::sort(out.begin(), out.end());
  return out;
}

ValidationReport dam_break_front(const Scene& scene, const ValidationOptions& o) {
  if (scene.blocks.size() != 1) throw std::invalid_argument("dam break validation: the scene needs exactly one block");
  const Box col = scene.blocks[0];
  const double g = glm::length(scene.gravity), a = col.max.x - scene.domain.min.x, H = col.max.y - col.min.y;
  const double end = o.time.value_or(scene.time.duration);
  const double ritter_speed = 2.0 * std::sqrt(g * H), h = scene.h();
  const double T_scale = std::sqrt(2.0 * g / a);  // T = t sqrt(2g/a)
  // The published data, when there.
  std::vector<std::vector<double>> table;
  std::string data_path;
  if (!o.data_dir.empty()) {
    data_path = (std::filesystem::path(o.data_dir) / "martin_moyce_1952_n2_2.csv").string();
    if (std::filesystem::exists(data_path)) table = read_data_table(data_path);
  }
  const auto data = front_data(table);
  // Koshizuka & Oka (1996): their n^2 = 2 experiment (series 1) and their MPS computation (series 2).
  std::vector<std::vector<double>> ko_table;
  std::string ko_path;
  if (!o.data_dir.empty()) {
    ko_path = (std::filesystem::path(o.data_dir) / "koshizuka_oka_1996_n2_2.csv").string();
    if (std::filesystem::exists(ko_path)) ko_table = read_data_table(ko_path);
  }
  const auto ko_exp = data_series(ko_table, 1.0), ko_mps = data_series(ko_table, 2.0);
  std::vector<double> ts, xs, hs;
  std::uint64_t k = 0;
  run_scene(scene, o.backend, o.backend_options, end, [&](const Snapshot& s) {
    ts.push_back(std::min(static_cast<double>(k++) * scene.output.every, end));
    xs.push_back(surge_front(s.particles, scene));
    hs.push_back(wall_column_height(s.particles, scene, 2.0 * h));
  });
  // The front's speed: a line fitted over the outputs after t* = 0.5 sqrt(H/g) (the column's
  // initial acceleration) until the front is within 2h of the far wall.
  const double t_start = 0.5 * std::sqrt(H / g), x_stop = scene.domain.max.x - 2.0 * h;
  std::vector<double> ft, fx;
  for (std::size_t i = 0; i < ts.size(); ++i)
    if (ts[i] >= t_start && xs[i] < x_stop) ft.push_back(ts[i]), fx.push_back(xs[i]);
  const LineFit fit = fit_line(ft, fx);
  double max_back = 0.0;  // largest backward step of the front
  for (std::size_t i = 1; i < xs.size(); ++i)
    if (xs[i - 1] < x_stop) max_back = std::max(max_back, xs[i - 1] - xs[i]);
  // Against the experiment: Z = x_f / a at each experimental T = t sqrt(2g/a) the run covers.
  std::vector<double> T_run, Z_run;
  for (std::size_t i = 0; i < ts.size(); ++i) T_run.push_back(ts[i] * T_scale), Z_run.push_back(xs[i] / a);
  const FrontComparison cmp = compare_front(T_run, Z_run, data, x_stop / a);
  // The same with the experiment's release delay taken out: the run's T shifted later by
  // kReleaseShiftT, the correction Lethe's Martin & Moyce benchmark applies to its simulations.
  std::vector<double> T_late;
  for (double T : T_run) T_late.push_back(T + kReleaseShiftT);
  const FrontComparison cmp_late = compare_front(T_late, Z_run, data, x_stop / a);
  const FrontComparison cmp_ko = compare_front(T_run, Z_run, ko_exp, x_stop / a);
  const FrontComparison cmp_mps = compare_front(T_run, Z_run, ko_mps, x_stop / a);
  // The published MPS front against the experiments, at the experiments' points inside its range
  // (no far wall: z_stop infinite).
  std::vector<double> T_mps, Z_mps;
  for (const auto& [T, Z] : ko_mps) T_mps.push_back(T), Z_mps.push_back(Z);
  const double inf = std::numeric_limits<double>::infinity();
  const FrontComparison mps_ko = compare_front(T_mps, Z_mps, ko_exp, inf);
  const FrontComparison mps_mm = compare_front(T_mps, Z_mps, data, inf);
  ValidationReport rep;
  rep.title = "Dam break surge front: " + scene.name;
  rep.csv_header = {"t_s",
                    "front_m",
                    "ritter_m",
                    "Z_front_over_a",
                    "T_t_sqrt_2g_over_a",
                    "wall_height_m",
                    "wall_height_over_H",
                    "t_sqrt_g_over_a"};
  for (std::size_t i = 0; i < ts.size(); ++i)
    rep.csv_rows.push_back({ts[i], xs[i], std::min(a + ritter_speed * ts[i], scene.domain.max.x), xs[i] / a,
                            ts[i] * T_scale, hs[i], hs[i] / H, ts[i] * std::sqrt(g / a)});
  const double ratio = fit.slope / ritter_speed;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  rep.figures = {{"front_speed", fit.slope},
                 {"ritter_speed", ritter_speed},
                 {"speed_ratio", ratio},
                 {"max_backward_step", max_back},
                 {"fit_points", static_cast<double>(ft.size())},
                 {"front_end", xs.empty() ? 0.0 : xs.back()},
                 {"front_Z_max_rel_error", cmp.max_rel_error},
                 {"front_Z_mean_rel_error", cmp.mean_rel_error},
                 {"front_exp_points", static_cast<double>(cmp.T.size())},
                 {"front_exp_T_max", cmp.T.empty() ? nan : cmp.T.back()},
                 {"front_Z_max_rel_error_release_shifted", cmp_late.max_rel_error},
                 {"front_Z_mean_rel_error_release_shifted", cmp_late.mean_rel_error},
                 {"front_exp_points_release_shifted", static_cast<double>(cmp_late.T.size())},
                 {"front_ko_exp_max_rel_error", cmp_ko.max_rel_error},
                 {"front_ko_exp_mean_rel_error", cmp_ko.mean_rel_error},
                 {"front_ko_exp_points", static_cast<double>(cmp_ko.T.size())},
                 {"front_mps_max_rel_error", cmp_mps.max_rel_error},
                 {"front_mps_mean_rel_error", cmp_mps.mean_rel_error},
                 {"front_mps_points", static_cast<double>(cmp_mps.T.size())},
                 {"mps_vs_ko_exp_max_rel_error", mps_ko.max_rel_error},
                 {"mps_vs_mm_max_rel_error", mps_mm.max_rel_error},
                 {"wall_height_end", hs.empty() ? nan : hs.back()},
                 {"wall_height_end_rel", hs.empty() ? nan : hs.back() / H}};
  std::ostringstream md;
  md << "Column a = " << fmt("%.3f", a) << " m wide, H = " << fmt("%.3f", H)
     << " m high (n^2 = H/a = " << fmt("%.3g", H / a) << "), on a dry bed; " << seed_particles(scene).size()
     << " particles, spacing " << scene.fluid.spacing << " m, on " << o.backend << ", to t = " << fmt("%.3f", end)
     << " s (T = " << fmt("%.2f", end * T_scale) << ").\n\n"
     << "Front x_f(t): the 99.5th percentile of x among particles within 2h of the floor, plus half a spacing. "
        "Ritter's dry-bed shallow-water solution: x_f = a + 2 sqrt(g H) t. The SPH front speed is a least-squares "
        "line through the outputs with t >= 0.5 sqrt(H/g) = "
     << fmt("%.3f", t_start) << " s and x_f < the far wall - 2h (" << ft.size() << " outputs).\n\n";
  if (!data.empty())
    md << "Experiment: Martin & Moyce (1952), Phil. Trans. R. Soc. A 244, 312-324, Figure 3, the n^2 = 2 series "
          "with a = 2.25 in, digitised in PySPH (pysph/examples/db_exp_data.py; "
       << data_path
       << "). The SPH Z = x_f / a is interpolated linearly between outputs at each experimental T = t sqrt(2g/a) "
          "inside the run, while x_f < the far wall - 2h ("
       << cmp.T.size() << " of the " << data.size() << " points); the relative error is |Z_sph - Z_exp| / Z_exp.\n\n";
  else
    md << "No experimental data (martin_moyce_1952_n2_2.csv in the data folder): no comparison with the "
          "experiment.\n\n";
  if (!ko_table.empty())
    md << "Koshizuka & Oka (1996), Nucl. Sci. Eng. 123, 421-434: their n^2 = 2 experiment (L = 0.146 m) and "
          "their computation of it with the MPS method, an incompressible particle method, digitised in PySPH ("
       << ko_path
       << "). The same interpolation gives the SPH Z at their points; the MPS front is set against both "
          "experiments the same way, to show how far a published particle method stands from them.\n\n";
  md << "Height at the back wall h_wall(t): the 99th percentile of y among particles within 2h of x = "
     << fmt("%.3g", scene.domain.min.x)
     << ", plus half a spacing. No published n^2 = 2 residual-height data is "
        "bundled, so it is reported, not compared.\n\n"
     << "| figure | value |\n|---|---:|\n"
     << "| SPH front speed | " << fmt("%.3f", fit.slope) << " m/s (R^2 " << fmt("%.4f", fit.r2) << ") |\n"
     << "| Ritter 2 sqrt(gH) | " << fmt("%.3f", ritter_speed) << " m/s |\n"
     << "| speed ratio | " << fmt("%.3f", ratio) << " |\n"
     << "| largest backward step of x_f | " << fmt("%.4f", max_back) << " m |\n"
     << "| Z against the experiment: max / mean relative error | " << fmt("%.4f", cmp.max_rel_error) << " / "
     << fmt("%.4f", cmp.mean_rel_error) << " (" << cmp.T.size()
     << " points, T <= " << fmt("%.3f", cmp.T.empty() ? nan : cmp.T.back()) << ") |\n"
     << "| Z against the experiment with the run's T shifted by +" << fmt("%.3f", kReleaseShiftT)
     << " (the release delay): max / mean relative error | " << fmt("%.4f", cmp_late.max_rel_error) << " / "
     << fmt("%.4f", cmp_late.mean_rel_error) << " (" << cmp_late.T.size() << " points) |\n"
     << "| Z against Koshizuka & Oka's experiment: max / mean relative error | " << fmt("%.4f", cmp_ko.max_rel_error)
     << " / " << fmt("%.4f", cmp_ko.mean_rel_error) << " (" << cmp_ko.T.size() << " points) |\n"
     << "| Z against Koshizuka & Oka's MPS computation: max / mean relative error | "
     << fmt("%.4f", cmp_mps.max_rel_error) << " / " << fmt("%.4f", cmp_mps.mean_rel_error) << " (" << cmp_mps.T.size()
     << " points) |\n"
     << "| the published MPS front against Koshizuka & Oka's / Martin & Moyce's experiment: max relative error | "
     << fmt("%.4f", mps_ko.max_rel_error) << " / " << fmt("%.4f", mps_mm.max_rel_error) << " |\n"
     << "| height at the back wall at the end, h_wall / H | " << fmt("%.4f", hs.empty() ? nan : hs.back()) << " m, "
     << fmt("%.4f", hs.empty() ? nan : hs.back() / H) << " |\n\n";
  if (!cmp.T.empty()) {
    md << "| T | Z experiment | Z SPH | relative error |\n|---:|---:|---:|---:|\n";
    for (std::size_t i = 0; i < cmp.T.size(); ++i)
      md << "| " << fmt("%.3f", cmp.T[i]) << " | " << fmt("%.3f", cmp.Z_exp[i]) << " | " << fmt("%.3f", cmp.Z_sph[i])
         << " | " << fmt("%.4f", std::abs(cmp.Z_sph[i] - cmp.Z_exp[i]) / cmp.Z_exp[i]) << " |\n";
    md << "\n";
  }
  md << "The CSV holds Z = x_f / a against T = t sqrt(2g/a), and h_wall; experiment.csv the published points "
        "(both n^2 = 2 series) with t and x_f for this a.\n";
  rep.markdown = md.str();
  std::ostringstream exp;
  exp << "# Martin & Moyce (1952) Figure 3, n^2 = 2 (from " << data_path << "); t_s, x_m: for a = " << a << " m\n"
      << "# T,Z,a_in,t_s,x_m\n";
  for (const auto& row : table)
    if (row.size() >= 2)
      exp << row[0] << "," << row[1] << "," << (row.size() >= 3 ? row[2] : 0.0) << "," << row[0] / T_scale << ","
          << row[1] * a << "\n";
  if (!table.empty()) rep.extra_files.emplace_back("experiment.csv", exp.str());
  if (!ko_table.empty()) {
    std::ostringstream ko;
    ko << "# Koshizuka & Oka (1996), n^2 = 2 (from " << ko_path
       << "); series 1 experiment, 2 MPS; t_s, x_m: for a = " << a << " m\n# T,Z,series,t_s,x_m\n";
    for (const auto& row : ko_table)
      if (row.size() >= 3)
        ko << row[0] << "," << row[1] << "," << row[2] << "," << row[0] / T_scale << "," << row[1] * a << "\n";
    rep.extra_files.emplace_back("koshizuka_oka.csv", ko.str());
  }
  double a_in = 0.0;
  for (const auto& row : table)
    if (row.size() >= 3) a_in = std::max(a_in, row[2]);
  rep.gnuplot =
      "set terminal pngcairo noenhanced size 800,800 font 'sans,10'\nset output 'validation.png'\n"
      "set multiplot layout 2,1\nset xrange [0:" +
      fmt("%.4g", end) +
      "]\n"
      "set xlabel 't (s)'\nset ylabel 'front x_f (m)'\nset key top left\n"
      "plot 'validation.csv' using 1:2 with linespoints pt 7 ps 0.6 title 'SPH front', "
      "'' using 1:3 with lines lw 2 title 'Ritter: a + 2 sqrt(gH) t'";
  if (!table.empty())
    rep.gnuplot += ", 'experiment.csv' using 4:($3 == " + fmt("%g", a_in) +
                   " ? $5 : 1/0) with points pt 5 ps 1.2 title 'Martin & Moyce 1952, n^2 = 2, a = " + fmt("%g", a_in) +
                   " in (scaled)', '' using 4:($3 != " + fmt("%g", a_in) +
                   " ? $5 : 1/0) with points pt 4 title 'Martin & Moyce 1952, n^2 = 2, smaller a (scaled)'";
  if (!ko_table.empty())
    rep.gnuplot +=
        ", 'koshizuka_oka.csv' using 4:($3 == 1 ? $5 : 1/0) with points pt 9 ps 1.2 title 'Koshizuka & Oka 1996, "
        "experiment (scaled)', '' using 4:($3 == 2 ? $5 : 1/0) with lines dt 3 lw 2 title 'Koshizuka & Oka 1996, MPS "
        "(scaled)'";
  rep.gnuplot +=
      "\nset ylabel 'height at the back wall h_wall (m)'\nset yrange [0:*]\nset key top right\n"
      "plot 'validation.csv' using 1:6 with linespoints pt 7 ps 0.6 title 'SPH h_wall'\n"
      "unset multiplot\n";
  return rep;
}

ValidationReport still_tank(const Scene& scene, const ValidationOptions& o) {
  const double rho0 = scene.fluid.rest_density, h = scene.h(), sp = scene.fluid.spacing;
  const double g = glm::length(scene.gravity);
  const double end = o.time.value_or(scene.time.duration), mass = scene.particle_mass();
  const HeightField terrain = build_height_field(scene);
  const auto seeded = seed_particles(scene);
  const double top0 = free_surface_height(seeded, sp);
  const double y_base = lowest_floor(scene, terrain, seeded);
  const double pe0 = potential_energy(seeded, mass, g, y_base);
  ValidationReport rep;
  rep.title = "Still tank: " + scene.name;
  rep.csv_header = {"t_s", "kinetic_energy_j", "density_std", "density_std_detrended", "max_speed"};
  std::uint64_t k = 0;
  const RunResult r = run_scene(scene, o.backend, o.backend_options, end, [&](const Snapshot& s) {
    const double t = std::min(static_cast<double>(k++) * scene.output.every, end);
    // Interior: farther than 2h from the side walls and the floor, and 2h below the initial surface.
    std::vector<double> y, q;
    double vmax = 0.0;
    for (std::size_t i = 0; i < s.particles.size(); ++i) {
      const glm::dvec3 x = s.particles[i].position;
      vmax = std::max(vmax, glm::length(s.particles[i].velocity));
      const glm::dvec3 lo = x - scene.domain.min, hi = scene.domain.max - x;
      const double clearance = x.y - floor_height(scene, terrain, x.x, x.z);
      if (std::min({lo.x, clearance, lo.z, hi.x, hi.z}) < 2.0 * h || x.y > top0 - 2.0 * h) continue;
      y.push_back(x.y), q.push_back(s.density[i] / rho0);
    }
    double mean = 0.0, var = 0.0, res = 0.0;
    for (double v : q) mean += v;
    if (!q.empty()) mean /= static_cast<double>(q.size());
    for (double v : q) var += (v - mean) * (v - mean);
    const LineFit f = fit_line(y, q);
    for (std::size_t i = 0; i < q.size(); ++i) {
      const double e = q[i] - (f.intercept + f.slope * y[i]);
      res += e * e;
    }
    const double n = std::max<double>(1.0, static_cast<double>(q.size()));
    rep.csv_rows.push_back({t, kinetic_energy(s, mass), std::sqrt(var / n), std::sqrt(res / n), vmax});
  });
  double ke_max = 0.0, noise_max = 0.0;
  for (const auto& row : rep.csv_rows) ke_max = std::max(ke_max, row[1]), noise_max = std::max(noise_max, row[3]);
  const auto& last = rep.csv_rows.back();
  const OnWall on_wall = count_on_wall(r.last.particles, scene, terrain, terrain_lift(terrain));
  const double ke_over_pe = pe0 > 0.0 ? last[1] / pe0 : std::numeric_limits<double>::quiet_NaN();
  // Decay: the kinetic energy at the end against its peak.
  rep.figures = {{"ke_max", ke_max},
                 {"ke_end", last[1]},
                 {"ke_decay", ke_max > 0 ? last[1] / ke_max : 0.0},
                 {"ke_over_pe", ke_over_pe},
                 {"pe_column", pe0},
                 {"on_wall", static_cast<double>(on_wall.any)},
                 {"on_box_wall", static_cast<double>(on_wall.box)},
                 {"on_terrain", static_cast<double>(on_wall.terrain)},
                 {"density_std_end", last[2]},
                 {"density_noise_end", last[3]},
                 {"density_noise_max", noise_max},
                 {"max_speed_end", last[4]}};
  std::ostringstream md;
  md << seed_particles(scene).size() << " particles at rest filling the bottom of the box, " << r.summary.steps
     << " steps to t = " << fmt("%.3f", r.summary.simulated_time) << " s on " << r.summary.backend << ".\n\n"
     << "Density noise: the standard deviation of rho/rho_0 over the interior particles (farther than 2h from the "
        "side walls and the floor and 2h below the initial surface), raw and after removing a least-squares line in "
        "y (the hydrostatic compression). PE: sum of m g (y - y_base) over the seeded liquid, y_base = "
     << fmt("%.4f", y_base)
     << " m the lowest floor point under it. On a wall: particles within 1e-7 m of a box wall (or at most "
        "terrain_eps above a height map) at the end.\n\n"
     << "| figure | value |\n|---|---:|\n"
     << "| kinetic energy: peak / at the end | " << fmt("%.3g", ke_max) << " / " << fmt("%.3g", last[1]) << " J |\n"
     << "| end / peak | " << fmt("%.3g", rep.figure("ke_decay")) << " |\n"
     << "| potential energy PE / kinetic energy at the end over PE | " << fmt("%.4g", pe0) << " J / "
     << fmt("%.3g", ke_over_pe) << " |\n"
     << "| particles on a wall at the end: any / a box wall / the height map | " << on_wall.any << " / " << on_wall.box
     << " / " << on_wall.terrain << " |\n"
     << "| largest speed at the end | " << fmt("%.3g", last[4]) << " m/s |\n"
     << "| density std at the end: raw / detrended | " << fmt("%.3g", last[2]) << " / " << fmt("%.3g", last[3])
     << " |\n"
     << "| density std detrended, largest over the run | " << fmt("%.3g", noise_max) << " |\n";
  rep.markdown = md.str();
  rep.gnuplot =
      "set xlabel 't (s)'\nset ylabel 'kinetic energy (J)'\nset y2label 'density std (detrended)'\n"
      "set logscale y\nset ytics nomirror\nset y2tics\nset key top right\n"
      "plot 'validation.csv' using 1:($2 > 0 ? $2 : 1e-12) with lines lw 2 title 'kinetic energy', "
      "'' using 1:4 axes x1y2 with lines lw 2 title 'density std (detrended)'\n";
  return rep;
}

// The liquid's height at the side wall x = domain.max.x, as wall_column_height at x = domain.min.x.
double far_wall_column_height(const std::vector<Particle>& ps, const Scene& scene, double band) {
  std::vector<double> y;
  for (const auto& p : ps)
    if (scene.domain.max.x - p.position.x <= band) y.push_back(p.position.y);
  if (y.empty()) return 0.0;
  return quantile(std::move(y), 0.99) + 0.5 * scene.fluid.spacing - scene.domain.min.y;
}

ValidationReport sloshing(const Scene& scene, const ValidationOptions& o) {
  if (scene.terrain.present()) throw std::invalid_argument("sloshing validation: the tank is the box, no terrain");
  if (!scene.emitters.empty()) throw std::invalid_argument("sloshing validation: the scene needs no emitters");
  const double g = glm::length(scene.gravity);
  if (!(g > 0.0) || std::abs(scene.gravity.x) > 1e-9 * g || std::abs(scene.gravity.z) > 1e-9 * g ||
      scene.gravity.y > 0.0)
    throw std::invalid_argument("sloshing validation: gravity must point along -y");
  const double rho0 = scene.fluid.rest_density, h = scene.h();
  const double end = o.time.value_or(scene.time.duration);
  const double L = scene.domain.max.x - scene.domain.min.x, W = scene.domain.max.z - scene.domain.min.z;
  const auto seeded = seed_particles(scene);
  // The still depth: the liquid's volume at rest density over the tank's floor.
  const double H = static_cast<double>(seeded.size()) * scene.particle_mass() / (rho0 * L * W);
  const double k = std::numbers::pi / L, period_theory = sloshing_period(g, L, H);
  const double x_mid = 0.5 * (scene.domain.min.x + scene.domain.max.x);
  std::vector<double> ts, xs, hl, hr;
  std::uint64_t step = 0;
  const RunResult r = run_scene(scene, o.backend, o.backend_options, end, [&](const Snapshot& s) {
    ts.push_back(std::min(static_cast<double>(step++) * scene.output.every, end));
    xs.push_back(centre_of_mass(s.particles).x - x_mid);
    hl.push_back(wall_column_height(s.particles, scene, 2.0 * h));
    hr.push_back(far_wall_column_height(s.particles, scene, 2.0 * h));
  });
  // The centre of mass's x about the tank's middle: the whole liquid's first moment, so every
  // particle's noise averages out, and the first mode's share of it is large (an even mode moves
  // it not at all, an odd mode n = 3, 5, ... by 1/n^2 of what the same surface amplitude of the
  // first does). The wall heights are quantised by the particles at the surface; their period is
  // a cross-check.
  const PeriodEstimate com = measure_period(ts, xs, 0.0);
  const PeriodEstimate wall = measure_period(ts, hl, H);
  const double err = (com.period_fit - period_theory) / period_theory;
  // A first-mode surface eta = a cos(k x) moves the centre of mass by -2 a L / (pi^2 H).
  const double wave_amplitude = com.amplitude * std::numbers::pi * std::numbers::pi * H / (2.0 * L);
  const double span = ts.empty() ? 0.0 : ts.back() - ts.front();
  ValidationReport rep;
  rep.title = "Sloshing tank, first mode: " + scene.name;
  rep.csv_header = {"t_s", "com_x_m", "com_x_fit_m", "wall_height_min_x_m", "wall_height_max_x_m"};
  for (std::size_t i = 0; i < ts.size(); ++i) rep.csv_rows.push_back({ts[i], xs[i], com.value(ts[i]), hl[i], hr[i]});
  rep.figures = {{"period", com.period_fit},
                 {"period_theory", period_theory},
                 {"period_error", err},
                 {"period_error_pct", 100.0 * err},
                 {"periods_fitted", span / com.period_fit},
                 {"period_crossings", com.period_crossings},
                 {"crossings", static_cast<double>(com.crossings)},
                 {"periods_crossings", com.crossings_span / com.period_crossings},
                 {"period_crossings_error", (com.period_crossings - period_theory) / period_theory},
                 {"fit_r2", com.r2},
                 {"damping", com.lambda},
                 {"com_amplitude", com.amplitude},
                 {"wave_amplitude", wave_amplitude},
                 {"ka", k * wave_amplitude},
                 {"length", L},
                 {"depth", H},
                 {"kH", k * H},
                 {"period_wall", wall.period_fit},
                 {"period_wall_crossings", wall.period_crossings}};
  std::ostringstream md;
  md << "A tank L = " << fmt("%.4g", L) << " m long (x) and " << fmt("%.4g", W)
     << " m wide (z), still depth H = " << fmt("%.4f", H)
     << " m (the seeded liquid's volume at rest density over the floor; kH = " << fmt("%.3f", k * H) << "); "
     << seeded.size() << " particles, spacing " << scene.fluid.spacing << " m, " << r.summary.steps
     << " steps to t = " << fmt("%.3f", r.summary.simulated_time) << " s on " << r.summary.backend
     << ", an output every " << scene.output.every << " s.\n\n"
     << "Theory: the first mode of linear potential flow in a rectangular tank (Faltinsen & Timokha 2009, "
        "\"Sloshing\"), omega^2 = g k tanh(k H), k = pi / L: T = "
     << fmt("%.5f", period_theory) << " s.\n\n"
     << "Measured on the centre of mass's x about the tank's middle: the first moment of the whole liquid, so "
        "the particles' noise averages out, and the first mode dominates it (an even mode does not move it, an odd "
        "mode n by 1/n^2 of the first's share for the same surface amplitude). Its period is the least-squares fit "
        "of a damped sinusoid c + e^{-lambda t} (a cos wt + b sin wt) over every output (T = 2 pi / w), and, as a "
        "check, twice the mean spacing of its crossings of the middle (linear interpolation between outputs). "
        "The liquid's height at the wall x = min (the 99th percentile of y within 2h of it, plus half a spacing) "
        "is fitted the same way as a second check; it is quantised by the surface's particles.\n\n"
     << "| figure | value |\n|---|---:|\n"
     << "| period, fit of the centre of mass's x | **" << fmt("%.5f", com.period_fit) << " s** (R^2 "
     << fmt("%.4f", com.r2) << ", " << fmt("%.2f", span / com.period_fit) << " periods, " << ts.size()
     << " outputs) |\n"
     << "| theory, linear potential flow | " << fmt("%.5f", period_theory) << " s |\n"
     << "| error | **" << fmt("%+.3f", 100.0 * err) << " %** |\n"
     << "| period from the crossings | " << fmt("%.5f", com.period_crossings) << " s (" << com.crossings
     << " crossings, " << fmt("%.2f", com.crossings_span / com.period_crossings) << " periods; error "
     << fmt("%+.3f", 100.0 * (com.period_crossings - period_theory) / period_theory) << " %) |\n"
     << "| period from the wall height: fit / crossings | " << fmt("%.5f", wall.period_fit) << " / "
     << fmt("%.5f", wall.period_crossings) << " s |\n"
     << "| damping lambda of the fit | " << fmt("%.4f", com.lambda) << " 1/s |\n"
     << "| amplitude: centre of mass / the first mode's surface a = A pi^2 H / (2L) / ka | "
     << fmt("%.4g", com.amplitude) << " m / " << fmt("%.4g", wave_amplitude) << " m / "
     << fmt("%.4f", k * wave_amplitude) << " |\n";
  rep.markdown = md.str();
  rep.gnuplot =
      "set multiplot layout 2,1\nset xlabel 't (s)'\nset ylabel 'centre of mass x - L/2 (m)'\nset key top right\n"
      "plot 'validation.csv' using 1:2 with points pt 7 ps 0.4 title 'SPH', '' using 1:3 with lines lw 2 title "
      "'damped sinusoid fit, T = " +
      fmt("%.4f", com.period_fit) + " s (theory " + fmt("%.4f", period_theory) +
      " s)'\nset ylabel 'height at the walls (m)'\n"
      "plot 'validation.csv' using 1:4 with lines lw 2 title 'x = min', '' using 1:5 with lines lw 2 title 'x = max'\n"
      "unset multiplot\n";
  return rep;
}

}  // namespace

ValidationReport run_validation(const Scene& scene, ValidationKind kind, const ValidationOptions& o) {
  ValidationReport rep;
  switch (kind) {
    case ValidationKind::Hydrostatic: rep = hydrostatic(scene, o); break;
    case ValidationKind::DamBreakFront: rep = dam_break_front(scene, o); break;
    case ValidationKind::StillTank: rep = still_tank(scene, o); break;
    case ValidationKind::Sloshing: rep = sloshing(scene, o); break;
  }
  rep.checks = checks_of(kind, rep);
  return rep;
}

}  // namespace fluid
