#include "validations.h"

#include "fluid/policy.h"
#include "metrics.h"
#include "run_scene.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>

namespace fluid {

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
  rep.figures = {{"slope_ratio", ratio},
                 {"r2", fit.r2},
                 {"interior_slope_ratio", ratio_in},
                 {"interior_r2", fit_in.r2},
                 {"max_rel_error", max_rel},
                 {"settle_rel", settle},
                 {"ke_end", ke_end},
                 {"ke_max", ke_max}};
  std::ostringstream md;
  md << "Column of " << s.particles.size() << " particles, initial height " << fmt("%.4f", height0)
     << " m, k = " << scene.fluid.stiffness << ", mu = " << scene.fluid.viscosity << ", " << r.summary.steps
     << " steps to t = " << fmt("%.3f", r.summary.simulated_time) << " s on " << r.summary.backend << ".\n\n"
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
  rep.gnuplot =
      "set xlabel 'depth below the free surface (m)'\nset ylabel 'pressure (Pa)'\nset key top left\n"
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
  rep.figures = {{"front_speed", fit.slope},
                 {"ritter_speed", ritter_speed},
                 {"speed_ratio", ratio},
                 {"max_backward_step", max_back},
                 {"fit_points", static_cast<double>(ft.size())},
                 {"front_end", xs.empty() ? 0.0 : xs.back()}};
  std::ostringstream md;
  md << "Column a = " << fmt("%.3f", a) << " m wide, H = " << fmt("%.3f", H) << " m high, on a dry bed; "
     << seed_particles(scene).size() << " particles, spacing " << scene.fluid.spacing << " m, on " << o.backend
     << ".\n\n"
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
  rep.gnuplot =
      "set xlabel 't (s)'\nset ylabel 'front x_f (m)'\nset key top left\n"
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
  rep.figures = {{"ke_max", ke_max},
                 {"ke_end", last[1]},
                 {"ke_decay", ke_max > 0 ? last[1] / ke_max : 0.0},
                 {"density_std_end", last[2]},
                 {"density_noise_end", last[3]},
                 {"density_noise_max", noise_max},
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

}  // namespace

ValidationReport run_validation(const Scene& scene, ValidationKind kind, const ValidationOptions& o) {
  switch (kind) {
    case ValidationKind::Hydrostatic: return hydrostatic(scene, o);
    case ValidationKind::DamBreakFront: return dam_break_front(scene, o);
    case ValidationKind::StillTank: return still_tank(scene, o);
  }
  throw std::invalid_argument("unknown validation kind");
}

}  // namespace fluid
