#include "validation.h"

#include "fluid/plan.h"
#include "fluid/policy.h"
#include "runner.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace fluid {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Metrics

DensityError density_error(const Snapshot& s, double rest_density) {
  DensityError e;
  std::size_t n = 0;
  for (double rho : s.density) {
    if (!std::isfinite(rho)) {
      e.max = std::numeric_limits<double>::infinity();
      continue;
    }
    const double r = std::abs(rho - rest_density) / rest_density;
    e.mean += r;
    e.max = std::max(e.max, r);
    ++n;
  }
  if (n) e.mean /= static_cast<double>(n);
  return e;
}

namespace {

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
glm::dvec3 closest_on_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + ab * (d1 / (d1 - d3));
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Triangles binned by the cells their bounding boxes overlap.
struct TriangleGrid {
  const SurfaceMesh& mesh;
  double cell = 0.0;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells;

  static std::int64_t key(std::int64_t i, std::int64_t j, std::int64_t k) {
    const std::int64_t o = 1 << 20;
    return ((i + o) << 42) | ((j + o) << 21) | (k + o);
  }
  glm::i64vec3 cell_of(const glm::dvec3& p) const {
    return {static_cast<std::int64_t>(std::floor(p.x / cell)), static_cast<std::int64_t>(std::floor(p.y / cell)),
            static_cast<std::int64_t>(std::floor(p.z / cell))};
  }

  explicit TriangleGrid(const SurfaceMesh& m) : mesh(m) {
    double len = 0.0;
    for (const auto& t : m.triangles) len += glm::length(m.positions[t.y] - m.positions[t.x]);
    cell = std::max(2.0 * len / static_cast<double>(std::max<std::size_t>(1, m.triangles.size())), 1e-9);
    for (std::uint32_t ti = 0; ti < m.triangles.size(); ++ti) {
      const auto& t = m.triangles[ti];
      const glm::dvec3 lo = glm::min(glm::min(m.positions[t.x], m.positions[t.y]), m.positions[t.z]);
      const glm::dvec3 hi = glm::max(glm::max(m.positions[t.x], m.positions[t.y]), m.positions[t.z]);
      const auto a = cell_of(lo), b = cell_of(hi);
      for (auto k = a.z; k <= b.z; ++k)
        for (auto j = a.y; j <= b.y; ++j)
          for (auto i = a.x; i <= b.x; ++i) cells[key(i, j, k)].push_back(ti);
    }
  }

  double distance(const glm::dvec3& p) const {
    const auto c = cell_of(p);
    double best = std::numeric_limits<double>::infinity();
    const auto visit = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
      const auto it = cells.find(key(i, j, k));
      if (it == cells.end()) return;
      for (std::uint32_t ti : it->second) {
        const auto& t = mesh.triangles[ti];
        const double d = glm::length(p - closest_on_triangle(p, mesh.positions[t.x], mesh.positions[t.y], mesh.positions[t.z]));
        best = std::min(best, d);
      }
    };
    // Rings of cells at Chebyshev distance r: every point of ring r + 1 is at least r cells away,
    // so once the best distance is within r cells nothing farther can beat it.
    for (std::int64_t r = 0; r < (1 << 19); ++r) {
      for (std::int64_t k = c.z - r; k <= c.z + r; ++k)
        for (std::int64_t j = c.y - r; j <= c.y + r; ++j)
          for (std::int64_t i = c.x - r; i <= c.x + r; ++i) {
            if (std::max({std::abs(i - c.x), std::abs(j - c.y), std::abs(k - c.z)}) != r) continue;
            visit(i, j, k);
          }
      if (best <= static_cast<double>(r) * cell) break;
    }
    return best;
  }
};

}  // namespace

double mean_vertex_to_mesh_distance(const SurfaceMesh& from, const SurfaceMesh& to) {
  if (from.positions.empty()) return to.triangles.empty() ? 0.0 : std::numeric_limits<double>::infinity();
  if (to.triangles.empty()) return std::numeric_limits<double>::infinity();
  const TriangleGrid grid(to);
  double sum = 0.0;
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(from.positions.size()); ++i)
    sum += grid.distance(from.positions[static_cast<std::size_t>(i)]);
  return sum / static_cast<double>(from.positions.size());
}

double surface_distance(const SurfaceMesh& a, const SurfaceMesh& b) {
  return 0.5 * (mean_vertex_to_mesh_distance(a, b) + mean_vertex_to_mesh_distance(b, a));
}

glm::dvec3 centre_of_mass(const std::vector<Particle>& ps) {
  glm::dvec3 c(0.0);
  for (const auto& p : ps) c += p.position;
  return ps.empty() ? c : c / static_cast<double>(ps.size());
}

std::optional<double> position_rms_by_id(const std::vector<Particle>& a, const std::vector<Particle>& b) {
  if (a.size() != b.size()) return std::nullopt;
  std::unordered_map<std::uint32_t, glm::dvec3> pos;
  for (const auto& p : b) pos[p.id] = p.position;
  double sum = 0.0;
  for (const auto& p : a) {
    const auto it = pos.find(p.id);
    if (it == pos.end()) return std::nullopt;
    const glm::dvec3 d = p.position - it->second;
    sum += glm::dot(d, d);
  }
  return a.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(a.size()));
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto k = static_cast<std::size_t>(std::clamp(std::ceil(q * static_cast<double>(v.size())) - 1.0, 0.0,
                                                     static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

double free_surface_height(const std::vector<Particle>& ps, double spacing) {
  std::vector<double> y;
  y.reserve(ps.size());
  for (const auto& p : ps) y.push_back(p.position.y);
  return quantile(std::move(y), 0.99) + 0.5 * spacing;
}

double surge_front(const std::vector<Particle>& ps, const Scene& scene) {
  std::vector<double> x;
  const double floor_band = scene.domain.min.y + 2.0 * scene.h();
  for (const auto& p : ps)
    if (p.position.y < floor_band) x.push_back(p.position.x);
  return quantile(std::move(x), 0.995) + 0.5 * scene.fluid.spacing;
}

// ---------------------------------------------------------------------------------------------
// Runs

namespace {

struct RunResult {
  RunSummary summary;
  Snapshot last;
};

// Runs the scene on a backend for `time` seconds, calling `at_output` at every output.
RunResult run_scene(const Scene& scene, const std::string& backend_name, const BackendOptions& bo, double time,
                    const std::function<void(const Snapshot&)>& at_output = {}) {
  PlanOptions po;
  po.surface = false;
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(scene.capacity()), terrain_for(scene, backend_name, bo), po);
  auto backend = make_backend(backend_name, plan, bo);
  backend->set_state(initial_state(seed_particles(scene)));
  RunConfig config;
  config.time = time;
  if (at_output) {
    // The runner numbers its outputs; the time of output k is k x every (or the end).
    config.frame = [&](std::uint64_t, const Snapshot& snap, const SurfaceMesh*) { at_output(snap); };
  }
  RunResult r;
  r.summary = run_simulation(*backend, config);
  r.last = backend->snapshot();
  return r;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

double step_bound(const Scene& scene) {
  const double h = scene.h(), cs = std::sqrt(scene.fluid.stiffness), g = glm::length(scene.gravity);
  double b = std::min(h / cs, kDtMax);
  if (g > 0.0) b = std::min(b, std::sqrt(h / g));
  if (scene.fluid.viscosity > 0.0) b = std::min(b, kViscLambda * h * h * scene.fluid.rest_density / scene.fluid.viscosity);
  return b;
}

Scene accuracy_variant(const Scene& scene, double spacing, double dt_factor, double cell_ratio) {
  Scene s = scene;
  s.fluid.spacing = spacing;
  s.surface.cell_ratio = cell_ratio;
  s.output.particles = false;
  s.output.surface = false;
  s.time.dt = dt_factor * step_bound(s);
  validate_scene(s);
  return s;
}

AccuracyResult run_accuracy(const Scene& scene, const AccuracyOptions& o) {
  const std::vector<double> spacings = o.spacings.empty() ? std::vector<double>{scene.fluid.spacing} : o.spacings;
  const std::vector<double> ratios = o.cell_ratios.empty() ? std::vector<double>{scene.surface.cell_ratio} : o.cell_ratios;
  if (o.dt_factors.empty()) throw std::invalid_argument("accuracy: no dt factor given");
  for (double f : o.dt_factors)
    if (!(f > 0.0)) throw std::invalid_argument("accuracy: dt factors must be positive, got " + fmt("%g", f));
  const double ref_spacing = o.ref_spacing.value_or(*std::min_element(spacings.begin(), spacings.end()) / 2.0);
  const double ref_factor = o.ref_dt_factor.value_or(*std::min_element(o.dt_factors.begin(), o.dt_factors.end()) / 2.0);
  const double ref_ratio = o.ref_cell_ratio.value_or(*std::min_element(ratios.begin(), ratios.end()));

  AccuracyResult res;
  res.scene = scene.name;
  const Scene ref_scene = accuracy_variant(scene, ref_spacing, ref_factor, ref_ratio);

  // Per output of a run: its centre of mass, and its particles where they are compared by id.
  struct Series {
    std::vector<glm::dvec3> com;
    std::vector<std::vector<Particle>> particles;
  };
  const auto measure = [&](const std::string& backend, const Scene& s, double factor, Series* series,
                           bool keep_particles) {
    AccuracyRow row;
    row.backend = backend;
    row.spacing = s.fluid.spacing;
    row.dt_factor = factor;
    row.dt = *s.time.dt;
    row.cell_ratio = s.surface.cell_ratio;
    RunResult r;
    try {
      r = run_scene(s, backend, o.backend_options, o.time, [&](const Snapshot& snap) {
        series->com.push_back(centre_of_mass(snap.particles));
        if (keep_particles) series->particles.push_back(snap.particles);
      });
    } catch (const std::exception& e) {
      row.failed = true;
      row.error = e.what();
      return std::make_pair(row, Snapshot{});
    }
    row.particles = r.summary.particles;
    row.steps = r.summary.steps;
    row.simulated = r.summary.simulated_time;
    row.wall_per_sim_s = r.summary.wall_time / r.summary.simulated_time;
    double ms = 0.0;
    for (const auto& p : r.summary.passes) ms += p.total_ms;
    row.gpu_per_sim_s = ms / 1000.0 / r.summary.simulated_time;
    row.density = density_error(r.last, s.fluid.rest_density);
    return std::make_pair(row, std::move(r.last));
  };

  if (o.verbose) std::fprintf(stderr, "reference: cpu, spacing %g, dt %g s\n", ref_spacing, *ref_scene.time.dt);
  Series ref_series;
  auto [ref_row, ref_snap] = measure("cpu", ref_scene, ref_factor, &ref_series, true);
  if (ref_row.failed) throw std::runtime_error("accuracy: the reference run failed: " + ref_row.error);
  const SurfaceMesh ref_surface = extract_surface(ref_scene, ref_snap.particles, ref_ratio);
  const glm::dvec3 ref_com = centre_of_mass(ref_snap.particles);
  ref_row.position_rms = 0.0;
  ref_row.position_rms_max = 0.0;
  res.reference = ref_row;

  for (const auto& backend : o.backends)
    for (double sp : spacings)
      for (double f : o.dt_factors)
        for (double cr : ratios) {
          const Scene s = accuracy_variant(scene, sp, f, cr);
          const bool by_id = std::abs(sp - ref_spacing) <= 1e-12 * ref_spacing;
          Series series;
          auto [row, snap] = measure(backend, s, f, &series, by_id);
          if (!row.failed) {
            row.surface_distance = surface_distance(extract_surface(s, snap.particles, cr), ref_surface);
            row.com_error = glm::length(centre_of_mass(snap.particles) - ref_com);
            if (by_id) row.position_rms = position_rms_by_id(snap.particles, ref_snap.particles);
            // Output k of both runs is at k x output.every (within a step of either).
            const std::size_t outputs = std::min(series.com.size(), ref_series.com.size());
            for (std::size_t k = 0; k < outputs; ++k) {
              row.com_error_max = std::max(row.com_error_max, glm::length(series.com[k] - ref_series.com[k]));
              if (!by_id) continue;
              const std::optional<double> rms = position_rms_by_id(series.particles[k], ref_series.particles[k]);
              if (rms) row.position_rms_max = std::max(row.position_rms_max.value_or(0.0), *rms);
            }
          }
          if (o.verbose)
            std::fprintf(stderr, "%s spacing %g dt factor %g cell %g: %s\n", backend.c_str(), sp, f, cr,
                         row.failed ? row.error.c_str()
                                    : ("surface " + fmt("%.3g m", row.surface_distance) + ", " +
                                       fmt("%.3g s wall per simulated s", row.wall_per_sim_s))
                                          .c_str());
          res.rows.push_back(row);
        }
  return res;
}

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
    csv << "backend,spacing,dt_factor,dt,cell_ratio,particles,steps,simulated_s,wall_per_sim_s,gpu_per_sim_s,"
           "density_err_mean,density_err_max,surface_distance_m,com_error_m,position_rms_m,com_error_max_m,"
           "position_rms_max_m,failed\n";
    const auto line = [&](const AccuracyRow& w, const std::string& name) {
      csv << name << ',' << w.spacing << ',' << w.dt_factor << ',' << w.dt << ',' << w.cell_ratio << ',' << w.particles
          << ',' << w.steps << ',' << w.simulated << ',' << w.wall_per_sim_s << ',' << w.gpu_per_sim_s << ','
          << w.density.mean << ',' << w.density.max << ',' << w.surface_distance << ',' << w.com_error << ','
          << opt(w.position_rms) << ',' << w.com_error_max << ',' << opt(w.position_rms_max) << ','
          << (w.failed ? 1 : 0) << '\n';
    };
    line(r.reference, "reference");
    for (const auto& w : r.rows) line(w, w.backend);
  }
  // One data block per backend (gnuplot's "index"), rows sorted by cost.
  std::vector<std::string> backends;
  for (const auto& w : r.rows)
    if (!w.failed && std::find(backends.begin(), backends.end(), w.backend) == backends.end()) backends.push_back(w.backend);
  {
    std::ofstream dat(fs::path(dir) / "accuracy.dat");
    for (const auto& b : backends) {
      std::vector<AccuracyRow> rows;
      for (const auto& w : r.rows)
        if (w.backend == b && !w.failed) rows.push_back(w);
      std::sort(rows.begin(), rows.end(), [](const auto& x, const auto& y) { return x.wall_per_sim_s < y.wall_per_sim_s; });
      dat << "# " << b << "\n";
      for (const auto& w : rows)
        dat << w.wall_per_sim_s << ' ' << w.gpu_per_sim_s << ' ' << std::max(w.surface_distance, 1e-9) << ' '
            << std::max(w.density.mean, 1e-12) << "\n";
      dat << "\n\n";
    }
  }
  bool plotted = false;
  if (!backends.empty()) {
    std::ofstream gp(fs::path(dir) / "accuracy.gp");
    gp << "set terminal pngcairo noenhanced size 1100,420 font 'sans,10'\nset output 'accuracy.png'\nset multiplot layout 1,2 title '"
       << r.scene << ": error at t = " << fmt("%g s", r.reference.simulated)
       << " against the CPU reference'\nset logscale xy\nset grid\nset key top right\nset ylabel 'surface distance to the reference (m)'\n";
    for (int panel = 0; panel < 2; ++panel) {
      gp << "set xlabel '" << (panel == 0 ? "wall time per simulated second (s)" : "pass (GPU) time per simulated second (s)")
         << "'\nplot ";
      for (std::size_t i = 0; i < backends.size(); ++i)
        gp << (i ? ", " : "") << "'accuracy.dat' index " << i << " using " << (panel + 1) << ":3 with linespoints pt 7 title '"
           << backends[i] << "'";
      gp << "\n";
    }
    gp << "unset multiplot\n";
    gp.close();
    plotted = run_gnuplot(dir, "accuracy.gp");
  }
  std::ofstream md(fs::path(dir) / "accuracy.md");
  md << "# Error against run time: " << r.scene << "\n\n"
     << "Reference: cpu at spacing " << r.reference.spacing << " m, dt " << r.reference.dt << " s (factor "
     << r.reference.dt_factor << "), surface cell ratio " << r.reference.cell_ratio << ", " << r.reference.particles
     << " particles, " << r.reference.steps << " steps to t = " << r.reference.simulated << " s ("
     << fmt("%.3g", r.reference.wall_per_sim_s) << " s wall per simulated s); its own density error: mean "
     << fmt("%.3g", r.reference.density.mean) << ", max " << fmt("%.3g", r.reference.density.max) << ".\n\n"
     << "| backend | spacing (m) | dt factor | dt (s) | cell ratio | particles | steps | wall s / sim s | pass s / sim s | "
        "density err mean | density err max | surface dist (m) | COM err (m) | position RMS (m) | "
        "COM err, max over the run (m) | position RMS, max over the run (m) |\n"
     << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& w : r.rows) {
    if (w.failed) {
      md << "| " << w.backend << " | " << w.spacing << " | " << w.dt_factor << " | " << fmt("%.3g", w.dt) << " | "
         << w.cell_ratio << " | failed: " << w.error << " |||||||||||\n";
      continue;
    }
    md << "| " << w.backend << " | " << w.spacing << " | " << w.dt_factor << " | " << fmt("%.3g", w.dt) << " | "
       << w.cell_ratio << " | " << w.particles << " | " << w.steps << " | " << fmt("%.3g", w.wall_per_sim_s) << " | "
       << fmt("%.3g", w.gpu_per_sim_s) << " | " << fmt("%.3g", w.density.mean) << " | " << fmt("%.3g", w.density.max)
       << " | " << fmt("%.3g", w.surface_distance) << " | " << fmt("%.3g", w.com_error) << " | "
       << (w.position_rms ? fmt("%.3g", *w.position_rms) : std::string("–")) << " | " << fmt("%.3g", w.com_error_max)
       << " | " << (w.position_rms_max ? fmt("%.3g", *w.position_rms_max) : std::string("–")) << " |\n";
  }
  md << "\n" << (plotted ? "![error against cost](accuracy.png)\n" : "The plot was skipped: gnuplot is not installed (Debian package gnuplot-nox).\n");
  return plotted;
}

// ---------------------------------------------------------------------------------------------
// Physical validation

std::optional<ValidationKind> validation_kind_from_name(const std::string& name) {
  if (name.rfind("hydrostatic", 0) == 0) return ValidationKind::Hydrostatic;
  if (name.rfind("dam_break", 0) == 0) return ValidationKind::DamBreakFront;
  if (name.rfind("still_tank", 0) == 0) return ValidationKind::StillTank;
  return std::nullopt;
}

double ValidationReport::figure(const std::string& name) const {
  for (const auto& [n, v] : figures)
    if (n == name) return v;
  throw std::out_of_range("no figure " + name);
}

namespace {

struct LineFit {
  double slope = 0.0, intercept = 0.0, r2 = 0.0;
};
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  LineFit f;
  const double n = static_cast<double>(x.size());
  if (x.size() < 2) return f;
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i], syy += y[i] * y[i];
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

ValidationReport hydrostatic(const Scene& scene, const ValidationOptions& o) {
  const double g = glm::length(scene.gravity), rho0 = scene.fluid.rest_density, sp = scene.fluid.spacing, h = scene.h();
  const double end = o.time.value_or(scene.time.duration);
  const auto seeded = seed_particles(scene);
  const double top0 = free_surface_height(seeded, sp), floor_y = scene.domain.min.y;
  const double height0 = top0 - floor_y;
  std::vector<std::pair<double, double>> series;  // (top, KE) per output
  const double mass = scene.particle_mass();
  const RunResult r = run_scene(scene, o.backend, o.backend_options, end, [&](const Snapshot& s) {
    series.emplace_back(free_surface_height(s.particles, sp), kinetic_energy(s, mass));
  });
  const Snapshot& s = r.last;
  const double top = free_surface_height(s.particles, sp);
  // Depth below the free surface; fit p against d below the top 2h (the surface layers' density deficit).
  std::vector<double> d, p, d_in, p_in;  // all below the top 2h; also above the floor's 2h (interior)
  const double bin = sp;
  const std::size_t nbins = static_cast<std::size_t>(std::ceil((top - floor_y) / bin)) + 1;
  std::vector<double> bin_sum(nbins, 0.0);
  std::vector<std::size_t> bin_n(nbins, 0);
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    const double depth = top - s.particles[i].position.y;
    if (depth < 0.0) continue;
    const auto b = std::min(nbins - 1, static_cast<std::size_t>(depth / bin));
    bin_sum[b] += s.pressure[i], ++bin_n[b];
    if (depth >= 2.0 * h) d.push_back(depth), p.push_back(s.pressure[i]);
    if (depth >= 2.0 * h && s.particles[i].position.y - floor_y >= 2.0 * h)
      d_in.push_back(depth), p_in.push_back(s.pressure[i]);
  }
  const LineFit fit = fit_line(d, p);
  const double ratio = fit.slope / (rho0 * g);
  // The layers on the floor carry the walls' share on top of the column's weight; the interior
  // fit leaves them out.
  const LineFit fit_in = fit_line(d_in, p_in);
  const double ratio_in = fit_in.slope / (rho0 * g);
  ValidationReport rep;
  rep.title = "Hydrostatic column: " + scene.name;
  rep.csv_header = {"depth_m", "mean_pressure_pa", "rho0_g_d_pa", "particles"};
  double max_rel = 0.0;
  for (std::size_t b = 0; b < nbins; ++b) {
    if (!bin_n[b]) continue;
    const double dc = (static_cast<double>(b) + 0.5) * bin, pm = bin_sum[b] / static_cast<double>(bin_n[b]);
    rep.csv_rows.push_back({dc, pm, rho0 * g * dc, static_cast<double>(bin_n[b])});
    if (dc >= 2.0 * h) max_rel = std::max(max_rel, std::abs(pm - rho0 * g * dc) / (rho0 * g * dc));
  }
  const double settle = (top - top0) / height0;
  const double ke_end = series.empty() ? 0.0 : series.back().second;
  double ke_max = 0.0;
  for (const auto& e : series) ke_max = std::max(ke_max, e.second);
  rep.figures = {{"slope_ratio", ratio}, {"r2", fit.r2}, {"interior_slope_ratio", ratio_in}, {"interior_r2", fit_in.r2},
                 {"max_rel_error", max_rel}, {"settle_rel", settle},
                 {"ke_end", ke_end}, {"ke_max", ke_max}};
  std::ostringstream md;
  md << "Column of " << s.particles.size() << " particles, initial height " << fmt("%.4f", height0) << " m, k = "
     << scene.fluid.stiffness << ", mu = " << scene.fluid.viscosity << ", " << r.summary.steps << " steps to t = "
     << fmt("%.3f", r.summary.simulated_time) << " s on " << r.summary.backend << ".\n\n"
     << "Depth d below the free surface (the 99th percentile of y plus half a spacing); particles' pressure fitted "
        "linearly against d for d >= 2h = "
     << fmt("%.3g", 2 * h) << " m (" << d.size() << " particles).\n\n"
     << "| figure | value |\n|---|---:|\n"
     << "| fitted slope dp/dd | " << fmt("%.1f", fit.slope) << " Pa/m |\n"
     << "| rho_0 g | " << fmt("%.1f", rho0 * g) << " Pa/m |\n"
     << "| slope ratio | " << fmt("%.4f", ratio) << " |\n"
     << "| intercept | " << fmt("%.1f", fit.intercept) << " Pa |\n"
     << "| R^2 | " << fmt("%.4f", fit.r2) << " |\n"
     << "| interior (2h above the floor too, " << d_in.size() << " particles): slope ratio, R^2 | "
     << fmt("%.4f", ratio_in) << ", " << fmt("%.4f", fit_in.r2) << " |\n"
     << "| max relative error of the bin means against rho_0 g d (d >= 2h) | " << fmt("%.4f", max_rel) << " |\n"
     << "| free surface at t = 0 / end | " << fmt("%.4f", top0) << " / " << fmt("%.4f", top) << " m |\n"
     << "| settling (height change / initial height) | " << fmt("%.4f", settle) << " |\n"
     << "| kinetic energy: max / at the end | " << fmt("%.3g", ke_max) << " / " << fmt("%.3g", ke_end) << " J |\n";
  rep.markdown = md.str();
  rep.gnuplot = "set xlabel 'depth below the free surface (m)'\nset ylabel 'pressure (Pa)'\nset key top left\n"
                "plot 'validation.csv' using 1:2 with points pt 7 title 'SPH, mean per depth bin', "
                "'' using 1:3 with lines lw 2 title 'rho_0 g d'\n";
  return rep;
}

ValidationReport dam_break_front(const Scene& scene, const ValidationOptions& o) {
  if (scene.blocks.size() != 1) throw std::invalid_argument("dam break validation: the scene needs exactly one block");
  const Box col = scene.blocks[0];
  const double g = glm::length(scene.gravity), a = col.max.x - scene.domain.min.x, H = col.max.y - col.min.y;
  const double end = o.time.value_or(scene.time.duration);
  const double ritter_speed = 2.0 * std::sqrt(g * H);
  std::vector<double> ts, xs;
  std::uint64_t k = 0;
  run_scene(scene, o.backend, o.backend_options, end, [&](const Snapshot& s) {
    ts.push_back(std::min(static_cast<double>(k++) * scene.output.every, end));
    xs.push_back(surge_front(s.particles, scene));
  });
  // The front's speed: a line fitted over the outputs after t* = 0.5 sqrt(H/g) (the column's
  // initial acceleration) until the front is within 2h of the far wall.
  const double t_start = 0.5 * std::sqrt(H / g), x_stop = scene.domain.max.x - 2.0 * scene.h();
  std::vector<double> ft, fx;
  for (std::size_t i = 0; i < ts.size(); ++i)
    if (ts[i] >= t_start && xs[i] < x_stop) ft.push_back(ts[i]), fx.push_back(xs[i]);
  const LineFit fit = fit_line(ft, fx);
  double max_back = 0.0;  // largest backward step of the front
  for (std::size_t i = 1; i < xs.size(); ++i)
    if (xs[i - 1] < x_stop) max_back = std::max(max_back, xs[i - 1] - xs[i]);
  ValidationReport rep;
  rep.title = "Dam break surge front: " + scene.name;
  rep.csv_header = {"t_s", "front_m", "ritter_m", "Z_front_over_a", "T_t_sqrt_2g_over_a"};
  for (std::size_t i = 0; i < ts.size(); ++i)
    rep.csv_rows.push_back({ts[i], xs[i], std::min(a + ritter_speed * ts[i], scene.domain.max.x), xs[i] / a,
                            ts[i] * std::sqrt(2.0 * g / a)});
  const double ratio = fit.slope / ritter_speed;
  rep.figures = {{"front_speed", fit.slope}, {"ritter_speed", ritter_speed}, {"speed_ratio", ratio},
                 {"max_backward_step", max_back}, {"fit_points", static_cast<double>(ft.size())},
                 {"front_end", xs.empty() ? 0.0 : xs.back()}};
  std::ostringstream md;
  md << "Column a = " << fmt("%.3f", a) << " m wide, H = " << fmt("%.3f", H) << " m high, on a dry bed; "
     << seed_particles(scene).size() << " particles, spacing " << scene.fluid.spacing << " m, on " << o.backend << ".\n\n"
     << "Front x_f(t): the 99.5th percentile of x among particles within 2h of the floor, plus half a spacing. "
        "Ritter's dry-bed shallow-water solution: x_f = a + 2 sqrt(g H) t. The SPH front speed is a least-squares "
        "line through the outputs with t >= 0.5 sqrt(H/g) = "
     << fmt("%.3f", t_start) << " s and x_f < the far wall - 2h (" << ft.size() << " outputs).\n\n"
     << "| figure | value |\n|---|---:|\n"
     << "| SPH front speed | " << fmt("%.3f", fit.slope) << " m/s (R^2 " << fmt("%.4f", fit.r2) << ") |\n"
     << "| Ritter 2 sqrt(gH) | " << fmt("%.3f", ritter_speed) << " m/s |\n"
     << "| speed ratio | " << fmt("%.3f", ratio) << " |\n"
     << "| largest backward step of x_f | " << fmt("%.4f", max_back) << " m |\n\n"
     << "The CSV also holds the nondimensional form of Martin & Moyce (1952): Z = x_f / a against T = t sqrt(2g/a).\n";
  rep.markdown = md.str();
  rep.gnuplot = "set xlabel 't (s)'\nset ylabel 'front x_f (m)'\nset key top left\n"
                "plot 'validation.csv' using 1:2 with linespoints pt 7 title 'SPH front', "
                "'' using 1:3 with lines lw 2 title 'Ritter: a + 2 sqrt(gH) t'\n";
  return rep;
}

ValidationReport still_tank(const Scene& scene, const ValidationOptions& o) {
  const double rho0 = scene.fluid.rest_density, h = scene.h(), sp = scene.fluid.spacing;
  const double end = o.time.value_or(scene.time.duration), mass = scene.particle_mass();
  const double top0 = free_surface_height(seed_particles(scene), sp);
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
      if (std::min({lo.x, lo.y, lo.z, hi.x, hi.z}) < 2.0 * h || x.y > top0 - 2.0 * h) continue;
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
  // Decay: the kinetic energy at the end against its peak.
  rep.figures = {{"ke_max", ke_max}, {"ke_end", last[1]}, {"ke_decay", ke_max > 0 ? last[1] / ke_max : 0.0},
                 {"density_std_end", last[2]}, {"density_noise_end", last[3]}, {"density_noise_max", noise_max},
                 {"max_speed_end", last[4]}};
  std::ostringstream md;
  md << seed_particles(scene).size() << " particles at rest filling the bottom of the box, " << r.summary.steps
     << " steps to t = " << fmt("%.3f", r.summary.simulated_time) << " s on " << r.summary.backend << ".\n\n"
     << "Density noise: the standard deviation of rho/rho_0 over the interior particles (farther than 2h from the "
        "side walls and the floor and 2h below the initial surface), raw and after removing a least-squares line in "
        "y (the hydrostatic compression).\n\n"
     << "| figure | value |\n|---|---:|\n"
     << "| kinetic energy: peak / at the end | " << fmt("%.3g", ke_max) << " / " << fmt("%.3g", last[1]) << " J |\n"
     << "| end / peak | " << fmt("%.3g", rep.figure("ke_decay")) << " |\n"
     << "| largest speed at the end | " << fmt("%.3g", last[4]) << " m/s |\n"
     << "| density std at the end: raw / detrended | " << fmt("%.3g", last[2]) << " / " << fmt("%.3g", last[3]) << " |\n"
     << "| density std detrended, largest over the run | " << fmt("%.3g", noise_max) << " |\n";
  rep.markdown = md.str();
  rep.gnuplot = "set xlabel 't (s)'\nset ylabel 'kinetic energy (J)'\nset y2label 'density std (detrended)'\n"
                "set logscale y\nset ytics nomirror\nset y2tics\nset key top right\n"
                "plot 'validation.csv' using 1:($2 > 0 ? $2 : 1e-12) with lines lw 2 title 'kinetic energy', "
                "'' using 1:4 axes x1y2 with lines lw 2 title 'density std (detrended)'\n";
  return rep;
}

}  // namespace

ValidationReport run_validation(const Scene& scene, ValidationKind kind, const ValidationOptions& o) {
  switch (kind) {
    case ValidationKind::Hydrostatic: return hydrostatic(scene, o);
    case ValidationKind::DamBreakFront: return dam_break_front(scene, o);
    case ValidationKind::StillTank: return still_tank(scene, o);
  }
  throw std::invalid_argument("unknown validation kind");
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
  {
    std::ofstream gp(fs::path(dir) / "validation.gp");
    gp << "set terminal pngcairo noenhanced size 800,500 font 'sans,10'\nset output 'validation.png'\nset datafile separator ','\n"
       << "set grid\nset title '" << rep.title << "'\n"
       << rep.gnuplot;
  }
  const bool plotted = run_gnuplot(dir, "validation.gp");
  std::ofstream md(fs::path(dir) / "validation.md");
  md << "# " << rep.title << "\n\n" << rep.markdown << "\n"
     << (plotted ? "![plot](validation.png)\n" : "The plot was skipped: gnuplot is not installed (Debian package gnuplot-nox).\n");
  return plotted;
}

}  // namespace fluid
