// The `stability` command: a map of a scene's stability over two of its settings.
//   fluidsim stability SCENE [--backend B] [--k-values 1,10,...] [--factors 0.1,...] [--time T]
//                            [--max-steps N] [--out DIR]
//   (DFSPH)                  [--density-errors 1e-4,...] [--cfl-values 0.25,...] ...
// WCSPH: for each k and each factor f the scene runs with fluid.stiffness = k and a fixed
// time.dt = f x dt_bound (policy.h: the adaptive step's bound at t = 0 for that k). DFSPH (its
// step has no stiffness): for each density tolerance eta and each CFL factor lambda the scene
// runs with fluid.density_error = eta and time.cfl = lambda on its adaptive step. Each run lasts T
// simulated seconds or at most N steps; it is stable when the runner's blow-up check never trips.
// Writes stability.csv, stability.md and, with gnuplot installed, stability.png.
#include "exit_codes.h"
#include "scene_arg.h"
#include "fluid/atomic_file.h"
#include "fluid/plan.h"
#include "fluid/policy.h"
#include "fluid/scene.h"
#include "fluid/simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

namespace fluid {

namespace fs = std::filesystem;

namespace {

// The map's two settings: WCSPH's stiffness k and step factor f, or DFSPH's density tolerance
// eta and CFL factor lambda (Cell::k and Cell::factor hold them).
struct Axes {
  bool dfsph = false;
  const char* x_name;  // the CSV's and the table's
  const char* y_name;
  const char* x_label;  // the picture's
  const char* y_label;
};
constexpr Axes kWcsphAxes{false, "stiffness", "factor", "stiffness k (m^2/s^2)", "step factor f (dt = f x dt bound)"};
constexpr Axes kDfsphAxes{true, "density_error", "cfl", "density tolerance eta (fluid.density_error)",
                          "CFL factor lambda (time.cfl)"};

struct Cell {
  double k = 0.0, factor = 0.0, dt = 0.0, bound = 0.0;  // DFSPH: eta, lambda, the mean dt, dt at rest
  std::string term;
  std::uint64_t steps = 0, planned_steps = 0;
  bool capped = false;
  double simulated = 0.0;
  bool stable = true;
  double density_error = 0.0;  // max |rho - rho_0| / rho_0 over the outputs
  double compression = 0.0;    // max (rho - rho_0) / rho_0 over the outputs
  double max_speed = 0.0;
  double wall = 0.0;
  std::string reason;                // the blow-up message
  double iterations = 0.0;           // DFSPH: the density solve's mean iterations a step
  std::uint32_t iterations_max = 0;  // and its most
};

std::string g(double v, int digits = 4) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

// A percentage for the map: 0.65%, 13%, 130%.
std::string pct(double fraction) {
  const double p = 100.0 * fraction;
  char b[32];
  if (!std::isfinite(p)) return "inf";
  std::snprintf(b, sizeof b, p >= 10.0 ? "%.0f%%" : "%.2g%%", p);
  return b;
}

std::string csv_quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// Written to .NAME.tmp and renamed (atomic_file.h): a stopped command leaves no half-written file.
void write_atomically(const fs::path& path, const std::string& text) { write_file_atomically(path.string(), text); }

std::string first_line_of_blow_up(const std::string& what) {
  // "... blew up at step N (t = T s): <what>. Lower ..." -> without the advice.
  const auto advice = what.find(". Lower ");
  return advice == std::string::npos ? what : what.substr(0, advice);
}

bool have_gnuplot() {
#if defined(_WIN32)
  return std::system("gnuplot --version > NUL 2>&1") == 0;
#else
  return std::system("gnuplot --version > /dev/null 2>&1") == 0;
#endif
}

// The map as a picture: one box per (k, factor), k on a log axis; stable boxes coloured by the
// maximum compression (log scale), unstable ones dark red with an X.
bool write_png(const fs::path& path, const Axes& axes, const std::vector<Cell>& cells, const std::vector<double>& ks,
               const std::vector<double>& factors, const std::string& title) {
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,560 font 'sans,10'\n";
  const std::string tmp = path.string() + ".tmp";
  gp << "set output '" << tmp << "'\n";
  gp << "set title '" << title << "' noenhanced\n";
  gp << "set xlabel '" << axes.x_label << "' noenhanced\nset ylabel '" << axes.y_label << "' noenhanced\n";
  gp << "set xtics (";
  for (std::size_t i = 0; i < ks.size(); ++i) gp << (i ? ", " : "") << "'" << g(ks[i]) << "' " << std::log10(ks[i]);
  gp << ")\nset ytics (";
  for (std::size_t j = 0; j < factors.size(); ++j) gp << (j ? ", " : "") << "'" << g(factors[j]) << "' " << j;
  gp << ")\n";
  const double x0 = std::log10(ks.front()), x1 = std::log10(ks.back());
  const double dx = ks.size() > 1 ? (x1 - x0) / static_cast<double>(ks.size() - 1) : 1.0;
  gp << "set xrange [" << x0 - 0.5 * dx << ":" << x1 + 0.5 * dx << "]\n";
  gp << "set yrange [-0.5:" << static_cast<double>(factors.size()) - 0.5 << "]\n";
  gp << "set logscale cb\nset cblabel 'max compression (rho - rho_0) / rho_0 of the stable runs'\n";
  gp << "set cbrange [1e-4:1]\nset palette defined (0 '#2c7bb6', 1 '#abd9e9', 2 '#ffffbf', 3 '#fdae61', 4 '#d7191c')\n";
  gp << "set style fill solid 1.0 border lc rgb 'white'\nunset key\n";
  gp << "$stable << EOD\n";
  const auto row = [&](const Cell& c) {
    const double x = std::log10(c.k);
    const auto j = static_cast<double>(std::find(factors.begin(), factors.end(), c.factor) - factors.begin());
    return g(x, 8) + " " + g(j) + " " + g(0.5 * dx, 8) + " 0.5 ";
  };
  for (const Cell& c : cells)
    if (c.stable) gp << row(c) << g(std::clamp(c.compression, 1e-4, 1.0)) << " \"" << pct(c.compression) << "\"\n";
  gp << "EOD\n$unstable << EOD\n";
  bool any_unstable = false;
  for (const Cell& c : cells)
    if (!c.stable) gp << row(c) << "0 \"X\"\n", any_unstable = true;
  if (!any_unstable) gp << "-100 -100 0 0 0 \"\"\n";  // gnuplot refuses an empty block
  gp << "EOD\n";
  gp << "plot $stable using 1:2:3:4:5 with boxxy fc palette, "
        "$unstable using 1:2:3:4 with boxxy fc rgb '#67000d', "
        "$stable using 1:2:6 with labels tc rgb 'black', "
        "$unstable using 1:2:6 with labels tc rgb 'white' font 'sans,14'\n";
  gp << "unset output\n";
#if defined(_WIN32)
  FILE* pipe = _popen("gnuplot", "w");
#else
  FILE* pipe = popen("gnuplot", "w");
#endif
  if (!pipe) return false;
  const std::string script = gp.str();
  std::fwrite(script.data(), 1, script.size(), pipe);
#if defined(_WIN32)
  const int rc = _pclose(pipe);
#else
  const int rc = pclose(pipe);
#endif
  if (rc != 0 || !fs::exists(tmp)) {
    std::error_code ec;
    fs::remove(tmp, ec);
    return false;
  }
  fs::rename(tmp, path);
  return true;
}

}  // namespace

int stability_command(const std::string& scene_path, const std::string& backend_name, std::vector<double> ks,
                      std::vector<double> factors, std::vector<double> etas, std::vector<double> cfls,
                      std::optional<double> time, std::uint64_t max_steps, const std::string& out_arg, bool validation,
                      int device) {
  return with_exit_codes([&] {
    const Scene base = load_scene_arg(scene_path);
    const Axes& axes = base.fluid.solver == Solver::Dfsph ? kDfsphAxes : kWcsphAxes;
    if (axes.dfsph && (!ks.empty() || !factors.empty()))
      throw SceneError(scene_path +
                       ": a DFSPH scene has no stiffness and an adaptive step: map it over "
                       "--density-errors and --cfl-values, not --k-values and --factors");
    if (!axes.dfsph && (!etas.empty() || !cfls.empty()))
      throw SceneError(scene_path +
                       ": --density-errors and --cfl-values map a DFSPH scene (fluid.solver \"dfsph\"); "
                       "this one is WCSPH: map it over --k-values and --factors");
    if (axes.dfsph) {
      ks = etas.empty() ? std::vector<double>{1e-4, 5e-4, 2e-3, 1e-2} : etas;
      factors = cfls.empty() ? std::vector<double>{0.25, 0.5, 0.75, 1.0} : cfls;
    }
    if (ks.empty()) ks = {1.0, 10.0, 100.0, 1e3, 1e4, 1e5, 1e6, 1e7};
    if (factors.empty()) factors = {0.1, 0.25, 0.5, 1.0, 1.5, 2.0};
    std::sort(ks.begin(), ks.end());
    std::sort(factors.begin(), factors.end());
    const double run_time = time.value_or(std::min(base.time.duration, 0.1));
    const fs::path out_dir = out_arg.empty() ? fs::path("out") / (base.name + "_stability") : fs::path(out_arg);
    fs::create_directories(out_dir);
    SimulationOptions so;
    so.backend = backend_name;
    so.backend_options = {validation, device, false};
    const auto particles = static_cast<std::uint32_t>(base.capacity());
    so.capacity = particles;
    so.surface = false;
    check_backend_name(backend_name);
    const HeightField terrain = bake_terrain(base, so.backend_options);  // once, for every run of the map

    std::vector<Cell> cells;
    const auto t_all = std::chrono::steady_clock::now();
    std::string device_name;
    for (const double k : ks)
      for (const double f : factors) {
        Cell c;
        c.k = k, c.factor = f;
        Scene sc = base;
        if (axes.dfsph) {
          // The adaptive step; its bound at rest (dt_bounds: the force bound sqrt(eta l / |g|),
          // method.md "DFSPH") is reported, and the run's mean dt after it.
          sc.fluid.density_error = k;
          sc.time.cfl = f;
          sc.time.dt.reset();
          const DtBound b = dt_bounds(sc);
          c.bound = b.dt(), c.term = b.term(), c.dt = c.bound;
        } else {
          sc.fluid.stiffness = k;
          const DtBound b = dt_bounds(sc);
          c.bound = b.dt(), c.term = b.term(), c.dt = f * c.bound;
          sc.time.dt = c.dt;
        }
        sc.time.duration = run_time;
        c.planned_steps = static_cast<std::uint64_t>(std::max(1.0, std::ceil(run_time / c.dt - 1e-9)));
        c.capped = c.planned_steps > max_steps;
        const std::uint64_t steps = std::min(c.planned_steps, max_steps);
        // About 20 snapshots per run for the density and speed maxima, no files.
        sc.output.every = std::max(c.dt, static_cast<double>(steps) * c.dt / 20.0);
        sc.output.particles = false, sc.output.surface = false;
        validate_scene(sc);
        Simulation sim(sc, so, terrain);
        device_name = sim.backend().device_name();
        RunConfig config;
        // WCSPH: the planned steps; DFSPH: to the run's time (its dt adapts), at most max_steps.
        if (!axes.dfsph || c.capped) config.steps = steps;
        config.progress = [&](std::uint64_t s, double, double) { c.steps = s; };
        const double rho0 = sc.fluid.rest_density;
        config.frame = [&](std::uint64_t, const Snapshot& snap, const SurfaceMesh*) {
          for (std::size_t i = 0; i < snap.particles.size(); ++i) {
            const double v = glm::length(snap.particles[i].velocity);
            c.max_speed = std::isnan(v) ? std::numeric_limits<double>::infinity() : std::max(c.max_speed, v);
            if (i < snap.density.size()) {
              const double e = (snap.density[i] - rho0) / rho0;
              c.density_error =
                  std::isnan(e) ? std::numeric_limits<double>::infinity() : std::max(c.density_error, std::abs(e));
              c.compression = std::isnan(e) ? std::numeric_limits<double>::infinity() : std::max(c.compression, e);
            }
          }
        };
        const auto t0 = std::chrono::steady_clock::now();
        try {
          const RunSummary s = sim.run(config);
          c.steps = s.steps, c.simulated = s.simulated_time;
          if (s.iterations && s.iterations->steps > 0) {
            c.iterations = static_cast<double>(s.iterations->density_sum) / static_cast<double>(s.iterations->steps);
            c.iterations_max = s.iterations->density_max;
          }
          if (axes.dfsph && c.steps > 0) c.dt = c.simulated / static_cast<double>(c.steps);
        } catch (const std::runtime_error& e) {
          const std::string what = e.what();
          if (what.find("blew up at step") == std::string::npos) throw;  // a device error, not a result
          c.stable = false;
          c.reason = first_line_of_blow_up(what);
          // The failing step (the progress callback has not seen it): "... blew up at step N".
          c.steps = std::strtoull(what.c_str() + what.find("blew up at step") + 15, nullptr, 10);
          const auto at = what.find("(t = ");
          c.simulated = axes.dfsph && at != std::string::npos ? std::strtod(what.c_str() + at + 5, nullptr)
                                                              : static_cast<double>(c.steps) * c.dt;
        }
        c.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::fprintf(stderr,
                     "%s = %-8s %s = %-5s dt = %-10s %-8s %5llu steps  max |rho-rho0|/rho0 %-8s max speed %-8s m/s  "
                     "%.1f s\n",
                     axes.dfsph ? "eta" : "k", g(k).c_str(), axes.dfsph ? "cfl" : "f", g(f).c_str(), g(c.dt).c_str(),
                     c.stable ? "stable" : "BLOW-UP", static_cast<unsigned long long>(c.steps),
                     g(c.density_error, 3).c_str(), g(c.max_speed, 3).c_str(), c.wall);
        cells.push_back(std::move(c));
      }
    const double wall_all = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_all).count();

    std::ostringstream csv;
    csv << axes.x_name << ',' << axes.y_name
        << ",dt_bound,bound_term,dt,planned_steps,max_steps,capped,steps,simulated_time,stable,"
           "max_density_error,max_compression,max_speed,wall_time_s,blow_up"
        << (axes.dfsph ? ",density_iterations_mean,density_iterations_max" : "") << '\n';
    for (const Cell& c : cells) {
      csv << g(c.k, 6) << ',' << g(c.factor) << ',' << g(c.bound, 6) << ',' << csv_quote(c.term) << ',' << g(c.dt, 6)
          << ',' << c.planned_steps << ',' << max_steps << ',' << (c.capped ? 1 : 0) << ',' << c.steps << ','
          << g(c.simulated, 6) << ',' << (c.stable ? 1 : 0) << ',' << g(c.density_error, 5) << ','
          << g(c.compression, 5) << ',' << g(c.max_speed, 5) << ',' << g(c.wall, 4) << ',' << csv_quote(c.reason);
      if (axes.dfsph) csv << ',' << g(c.iterations, 4) << ',' << c.iterations_max;
      csv << '\n';
    }
    write_atomically(out_dir / "stability.csv", csv.str());

    std::ostringstream md;
    md << "# Stability map of " << base.name << "\n\n"
       << "Backend " << backend_name << " on " << device_name << "; " << particles << " particles; each run "
       << g(run_time) << " s simulated "
       << (axes.dfsph ? "on the DFSPH solver's adaptive step at fluid.density_error = eta and time.cfl = lambda"
                      : "at a fixed dt = f x dt_bound(k)")
       << ", or at most " << max_steps << " steps (capped runs marked *). A cell: stable or BLOW-UP (step), "
       << (axes.dfsph ? "max (rho - rho_0) / rho_0, max speed, the mean dt and the density solve's mean / most "
                        "iterations a step"
                      : "max (rho - rho_0) / rho_0, max speed")
       << ". All " << cells.size() << " runs took " << g(wall_all, 3) << " s.\n\n| "
       << (axes.dfsph ? "eta \\ lambda | dt at rest |" : "k \\ f | dt_bound |");
    for (double f : factors) md << ' ' << g(f) << " |";
    md << "\n|---|---:|";
    for (std::size_t j = 0; j < factors.size(); ++j) md << "---|";
    md << '\n';
    for (double k : ks) {
      md << "| " << g(k) << " |";
      bool first = true;
      for (const Cell& c : cells) {
        if (c.k != k) continue;
        if (first) md << ' ' << g(c.bound, 3) << " s (" << c.term.substr(0, c.term.find(' ')) << ") |", first = false;
        if (!c.stable) md << " **BLOW-UP** (step " << c.steps << ") |";
        else if (axes.dfsph)
          md << " ok" << (c.capped ? "*" : "") << ' ' << pct(c.compression) << ", " << g(c.max_speed, 3) << " m/s, "
             << g(c.dt * 1e3, 3) << " ms, " << g(c.iterations, 3) << " / " << c.iterations_max << " |";
        else md << " ok" << (c.capped ? "*" : "") << ' ' << pct(c.compression) << ", " << g(c.max_speed, 3) << " m/s |";
      }
      md << '\n';
    }
    md << "\nmax |rho - rho_0| / rho_0 (with the free surface's deficit) and the blow-up messages are in "
          "stability.csv.\n";
    write_atomically(out_dir / "stability.md", md.str());

    bool png = false;
    if (!have_gnuplot())
      std::fprintf(stderr, "fluidsim: gnuplot not found: stability.png skipped (Debian package gnuplot-nox)\n");
    else if (!(png = write_png(out_dir / "stability.png", axes, cells, ks, factors,
                               "stability of " + base.name + " (" + backend_name + ", " + g(run_time) + " s or " +
                                   std::to_string(max_steps) + " steps)")))
      std::fprintf(stderr, "fluidsim: gnuplot failed: stability.png skipped\n");
    std::size_t stable = 0;
    for (const Cell& c : cells) stable += c.stable;
    std::printf(
        "%s stability: %zu of %zu runs stable (%zu %s x %zu %s) on %s in %.1f s; %s/stability.csv, "
        "stability.md%s\n",
        base.name.c_str(), stable, cells.size(), ks.size(), axes.dfsph ? "density tolerances" : "k", factors.size(),
        axes.dfsph ? "CFL factors" : "factors", backend_name.c_str(), wall_all, out_dir.string().c_str(),
        png ? ", stability.png" : " (no picture)");
    return 0;
  });
}

}  // namespace fluid
