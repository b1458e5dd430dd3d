#include "reports.h"

#include "run_scene.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <vector>

namespace fluid {

namespace fs = std::filesystem;

bool run_gnuplot(const std::string& dir, const std::string& script_name) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) return false;
  const std::string cmd = "cd '" + dir + "' && gnuplot '" + script_name + "' >/dev/null 2>gnuplot.log";
  return std::system(cmd.c_str()) == 0;
}

bool write_accuracy_report(const std::string& dir, const AccuracyResult& r) {
  fs::create_directories(dir);
  const auto opt = [](const std::optional<double>& v) { return v ? fmt("%.6g", *v) : std::string(""); };
  {
    std::ofstream csv(fs::path(dir) / "accuracy.csv");
    csv << "backend,solver,spacing,dt_factor,dt,cell_ratio,particles,steps,simulated_s,wall_per_sim_s,gpu_per_sim_s,"
           "density_err_mean,density_err_max,surface_distance_m,com_error_m,position_rms_m,com_error_max_m,"
           "position_rms_max_m,failed\n";
    const auto line = [&](const AccuracyRow& w, const std::string& name) {
      csv << name << ',' << solver_name(w.solver) << ',' << w.spacing << ',' << w.dt_factor << ',' << w.dt << ','
          << w.cell_ratio << ',' << w.particles << ',' << w.steps << ',' << w.simulated << ',' << w.wall_per_sim_s
          << ',' << w.gpu_per_sim_s << ',' << w.density.mean << ',' << w.density.max << ',' << w.surface_distance << ','
          << w.com_error << ',' << opt(w.position_rms) << ',' << w.com_error_max << ',' << opt(w.position_rms_max)
          << ',' << (w.failed ? 1 : 0) << '\n';
    };
    line(r.reference, "reference");
    for (const auto& w : r.rows) line(w, w.backend);
  }
  // One data block per backend and solver (gnuplot's "index"), rows sorted by cost.
  const auto curve = [](const AccuracyRow& w) { return w.backend + " " + solver_name(w.solver); };
  std::vector<std::string> curves;
  for (const auto& w : r.rows)
    if (!w.failed && std::find(curves.begin(), curves.end(), curve(w)) == curves.end()) curves.push_back(curve(w));
  {
    std::ofstream dat(fs::path(dir) / "accuracy.dat");
    for (const auto& c : curves) {
      std::vector<AccuracyRow> rows;
      for (const auto& w : r.rows)
        if (curve(w) == c && !w.failed) rows.push_back(w);
      std::sort(rows.begin(), rows.end(),
                [](const auto& x, const auto& y) { return x.wall_per_sim_s < y.wall_per_sim_s; });
      dat << "# " << c << "\n";
      for (const auto& w : rows)
        dat << w.wall_per_sim_s << ' ' << w.gpu_per_sim_s << ' ' << std::max(w.surface_distance, 1e-9) << ' '
            << std::max(w.density.mean, 1e-12) << "\n";
      dat << "\n\n";
    }
  }
  bool plotted = false;
  if (!curves.empty()) {
    std::ofstream gp(fs::path(dir) / "accuracy.gp");
    gp << "set terminal pngcairo noenhanced size 1100,420 font 'sans,10'\nset output 'accuracy.png'\nset multiplot "
          "layout 1,2 title '"
       << r.scene << ": error at t = " << fmt("%g s", r.reference.simulated)
       << " against the CPU reference'\nset logscale xy\nset grid\nset key top right\nset ylabel 'surface distance to "
          "the reference (m)'\n";
    for (int panel = 0; panel < 2; ++panel) {
      gp << "set xlabel '"
         << (panel == 0 ? "wall time per simulated second (s)" : "pass (GPU) time per simulated second (s)")
         << "'\nplot ";
      for (std::size_t i = 0; i < curves.size(); ++i)
        gp << (i ? ", " : "") << "'accuracy.dat' index " << i << " using " << (panel + 1)
           << ":3 with linespoints pt 7 title '" << curves[i] << "'";
      gp << "\n";
    }
    gp << "unset multiplot\n";
    gp.close();
    plotted = run_gnuplot(dir, "accuracy.gp");
  }
  std::ofstream md(fs::path(dir) / "accuracy.md");
  md << "# Error against run time: " << r.scene << "\n\n"
     << "Reference: cpu, " << solver_name(r.reference.solver) << ", at spacing " << r.reference.spacing << " m, dt "
     << r.reference.dt << " s (factor " << r.reference.dt_factor << "), surface cell ratio " << r.reference.cell_ratio
     << ", " << r.reference.particles << " particles, " << r.reference.steps
     << " steps to t = " << r.reference.simulated << " s (" << fmt("%.3g", r.reference.wall_per_sim_s)
     << " s wall per simulated s); its own density error: mean " << fmt("%.3g", r.reference.density.mean) << ", max "
     << fmt("%.3g", r.reference.density.max) << ".\n\n"
     << "| backend | solver | spacing (m) | dt factor | dt (s) | cell ratio | particles | steps | wall s / sim s | "
        "pass s / sim "
        "s | "
        "density err mean | density err max | surface dist (m) | COM err (m) | position RMS (m) | "
        "COM err, max over the run (m) | position RMS, max over the run (m) |\n"
     << "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& w : r.rows) {
    if (w.failed) {
      md << "| " << w.backend << " | " << solver_name(w.solver) << " | " << w.spacing << " | " << w.dt_factor << " | "
         << fmt("%.3g", w.dt) << " | " << w.cell_ratio << " | failed: " << w.error << " |||||||||||\n";
      continue;
    }
    md << "| " << w.backend << " | " << solver_name(w.solver) << " | " << w.spacing << " | " << w.dt_factor << " | "
       << fmt("%.3g", w.dt) << " | " << w.cell_ratio << " | " << w.particles << " | " << w.steps << " | "
       << fmt("%.3g", w.wall_per_sim_s) << " | " << fmt("%.3g", w.gpu_per_sim_s) << " | " << fmt("%.3g", w.density.mean)
       << " | " << fmt("%.3g", w.density.max) << " | " << fmt("%.3g", w.surface_distance) << " | "
       << fmt("%.3g", w.com_error) << " | " << (w.position_rms ? fmt("%.3g", *w.position_rms) : std::string("–"))
       << " | " << fmt("%.3g", w.com_error_max) << " | "
       << (w.position_rms_max ? fmt("%.3g", *w.position_rms_max) : std::string("–")) << " |\n";
  }
  md << "\n"
     << (plotted ? "![error against cost](accuracy.png)\n"
                 : "The plot was skipped: gnuplot is not installed (Debian package gnuplot-nox).\n");
  return plotted;
}

std::string check_value(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

std::string check_range(const ValidationCheck& c) {
  if (c.lo == c.hi) return check_value(c.lo);
  if (c.lo == 0.0) return "at most " + check_value(c.hi);  // a figure that is never negative
  return "[" + check_value(c.lo) + ", " + check_value(c.hi) + "]";
}

bool write_validation_report(const std::string& dir, const ValidationReport& rep) {
  fs::create_directories(dir);
  {
    std::ofstream csv(fs::path(dir) / "validation.csv");
    for (std::size_t i = 0; i < rep.csv_header.size(); ++i) csv << (i ? "," : "# ") << rep.csv_header[i];
    csv << "\n";
    for (const auto& row : rep.csv_rows) {
      for (std::size_t i = 0; i < row.size(); ++i) csv << (i ? "," : "") << row[i];
      csv << "\n";
    }
  }
  for (const auto& [name, contents] : rep.extra_files) std::ofstream(fs::path(dir) / name) << contents;
  {
    std::ofstream gp(fs::path(dir) / "validation.gp");
    gp << "set terminal pngcairo noenhanced size 800,500 font 'sans,10'\nset output 'validation.png'\nset datafile "
          "separator ','\n"
       << "set grid\nset title '" << rep.title << "'\n"
       << rep.gnuplot;
  }
  const bool plotted = run_gnuplot(dir, "validation.gp");
  std::ofstream md(fs::path(dir) / "validation.md");
  md << "# " << rep.title << "\n\n";
  if (!rep.checks.empty()) {
    md << "| target | figure | measured | allowed | verdict |\n|---|---|---:|---|---|\n";
    for (const ValidationCheck& c : rep.checks)
      md << "| " << c.target << " | `" << c.figure << "` | " << check_value(c.value) << " | " << check_range(c) << " | "
         << (c.pass() ? "pass" : "**fail**") << " |\n";
    md << "\n";
  }
  md << rep.markdown << "\n"
     << (plotted ? "![plot](validation.png)\n"
                 : "The plot was skipped: gnuplot is not installed (Debian package gnuplot-nox).\n");
  return plotted;
}

}  // namespace fluid
