#include "accuracy_sweep.h"

#include "fluid/policy.h"
#include "run_scene.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace fluid {

double step_bound(const Scene& scene) {
  if (scene.fluid.solver == Solver::Dfsph) return dt_bounds(scene).dt();
  const double h = scene.h(), cs = std::sqrt(scene.fluid.stiffness), g = glm::length(scene.gravity);
  double b = std::min(h / cs, kDtMax);
  if (g > 0.0) b = std::min(b, std::sqrt(h / g));
  if (scene.fluid.viscosity > 0.0)
    b = std::min(b, kViscLambda * h * h * scene.fluid.rest_density / scene.fluid.viscosity);
  return b;
}

Scene accuracy_variant(const Scene& scene, Solver solver, double spacing, double dt_factor, double cell_ratio) {
  Scene s = scene;
  s.fluid.solver = solver;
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
  const std::vector<double> ratios =
      o.cell_ratios.empty() ? std::vector<double>{scene.surface.cell_ratio} : o.cell_ratios;
  if (o.dt_factors.empty()) throw std::invalid_argument("accuracy: no dt factor given");
  for (double f : o.dt_factors)
    if (!(f > 0.0)) throw std::invalid_argument("accuracy: dt factors must be positive, got " + fmt("%g", f));
  const double ref_spacing = o.ref_spacing.value_or(*std::min_element(spacings.begin(), spacings.end()) / 2.0);
  const double ref_factor = o.ref_dt_factor.value_or(*std::min_element(o.dt_factors.begin(), o.dt_factors.end()) / 2.0);
  const double ref_ratio = o.ref_cell_ratio.value_or(*std::min_element(ratios.begin(), ratios.end()));
  const Solver ref_solver = o.ref_solver.value_or(scene.fluid.solver);
  const std::vector<Solver> solvers = o.solvers.empty() ? std::vector<Solver>{scene.fluid.solver} : o.solvers;

  AccuracyResult res;
  res.scene = scene.name;
  const Scene ref_scene = accuracy_variant(scene, ref_solver, ref_spacing, ref_factor, ref_ratio);

  // Per output of a run: its centre of mass, and its particles where they are compared by id.
  struct Series {
    std::vector<glm::dvec3> com;
    std::vector<std::vector<Particle>> particles;
  };
  const auto measure = [&](const std::string& backend, const Scene& s, double factor, Series* series,
                           bool keep_particles) {
    AccuracyRow row;
    row.backend = backend;
    row.solver = s.fluid.solver;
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

  if (o.verbose)
    std::fprintf(stderr, "reference: cpu, %s, spacing %g, dt %g s\n", solver_name(ref_solver), ref_spacing,
                 *ref_scene.time.dt);
  Series ref_series;
  auto [ref_row, ref_snap] = measure("cpu", ref_scene, ref_factor, &ref_series, true);
  if (ref_row.failed) throw std::runtime_error("accuracy: the reference run failed: " + ref_row.error);
  const SurfaceMesh ref_surface = extract_surface(ref_scene, ref_snap.particles, ref_ratio);
  const glm::dvec3 ref_com = centre_of_mass(ref_snap.particles);
  ref_row.position_rms = 0.0;
  ref_row.position_rms_max = 0.0;
  res.reference = ref_row;

  for (const Solver solver : solvers)
    for (const auto& backend : o.backends)
      for (double sp : spacings)
        for (double f : o.dt_factors)
          for (double cr : ratios) {
            const Scene s = accuracy_variant(scene, solver, sp, f, cr);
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
              std::fprintf(stderr, "%s %s spacing %g dt factor %g cell %g: %s\n", backend.c_str(), solver_name(solver),
                           sp, f, cr,
                           row.failed ? row.error.c_str()
                                      : ("surface " + fmt("%.3g m", row.surface_distance) + ", " +
                                         fmt("%.3g s wall per simulated s", row.wall_per_sim_s))
                                            .c_str());
            res.rows.push_back(row);
          }
  return res;
}

}  // namespace fluid
