// The measuring machinery of fluidsim accuracy and fluidsim validate (apps/common/validation.h):
// metrics on hand-made inputs with known answers, and short runs that must measure physics.
#include "validation.h"

#include "fluid/scene.h"
#include "fluid/surface.h"
#include "temp_dir.h"

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include <cmath>
#include <filesystem>

using namespace fluid;

namespace {

// Marching cubes of a sphere's signed field, radius r, on a grid of `cell` around the origin.
SurfaceMesh sphere_mesh(double r, double cell) {
  SurfaceGrid g;
  g.cell = cell;
  const auto n = static_cast<unsigned>(std::ceil(0.6 / cell));
  g.dims = {n, n, n};
  g.origin = glm::dvec3(-0.3);
  std::vector<double> v(g.corners());
  for (std::size_t k = 0; k <= n; ++k)
    for (std::size_t j = 0; j <= n; ++j)
      for (std::size_t i = 0; i <= n; ++i) v[g.corner_index(i, j, k)] = r - glm::length(g.corner_position(i, j, k));
  return marching_cubes(g, v, 0.0);
}

Scene load(const char* rel) { return load_scene(std::string(FLUID_SOURCE_DIR) + "/scenes/validation/" + rel); }

}  // namespace

TEST_CASE("surface distance: zero for the same mesh, the radius difference for two spheres", "[validation]") {
  const SurfaceMesh a = sphere_mesh(0.1, 0.01), b = sphere_mesh(0.12, 0.01);
  CHECK(surface_distance(a, a) < 1e-12);
  // Vertices lie on the sphere within marching cubes' interpolation error (well under a cell).
  CHECK(surface_distance(a, b) == Approx(0.02).margin(0.002));
  CHECK(mean_vertex_to_mesh_distance(a, b) == Approx(0.02).margin(0.002));
  CHECK(std::isinf(surface_distance(a, SurfaceMesh{})));
}

TEST_CASE("density error, centre of mass, RMS by id and the front on hand-made particles", "[validation]") {
  Snapshot s;
  s.density = {1000.0, 1010.0, 990.0, 1030.0};
  const DensityError e = density_error(s, 1000.0);
  CHECK(e.mean == Approx(0.0125));
  CHECK(e.max == Approx(0.03));

  std::vector<Particle> a, b;
  for (std::uint32_t i = 0; i < 100; ++i) {
    a.push_back({glm::dvec3(0.01 * i, 0.0, 0.0), i, glm::dvec3(0.0)});
    b.push_back({glm::dvec3(0.01 * i, 0.003, 0.004), 99 - i, glm::dvec3(0.0)});  // other order: matched by id
  }
  CHECK(glm::length(centre_of_mass(a) - glm::dvec3(0.495, 0.0, 0.0)) < 1e-12);
  // Matched by id, particle i of a meets the particle of b with id i, at x = 0.01 (99 - i).
  double expect = 0.0;
  for (int i = 0; i < 100; ++i) expect += std::pow(0.01 * (99 - 2 * i), 2) + 0.005 * 0.005;
  REQUIRE(position_rms_by_id(a, b).has_value());
  CHECK(*position_rms_by_id(a, b) == Approx(std::sqrt(expect / 100.0)));
  b.pop_back();
  CHECK_FALSE(position_rms_by_id(a, b).has_value());

  // The front ignores particles above 2h of the floor and the 0.5% farthest out.
  Scene scene = load("dam_break_front.json");
  std::vector<Particle> ps;
  for (std::uint32_t i = 0; i < 1000; ++i) ps.push_back({glm::dvec3(0.001 * i, 0.01, 0.05), i, glm::dvec3(0.0)});
  ps.push_back({glm::dvec3(1.3, 0.3, 0.05), 1000, glm::dvec3(0.0)});  // a splash high up
  for (std::uint32_t i = 0; i < 4; ++i)
    ps.push_back({glm::dvec3(1.2, 0.01, 0.05), 1001 + i, glm::dvec3(0.0)});  // spray
  CHECK(surge_front(ps, scene) == Approx(0.999 + 0.5 * scene.fluid.spacing).margin(0.0015));
}

TEST_CASE("dam break validation: the front moves forward and within a factor of Ritter's speed", "[validation]") {
  const Scene scene = load("dam_break_front.json");
  ValidationOptions o;
  o.time = 0.3;
  const ValidationReport r = run_validation(scene, ValidationKind::DamBreakFront, o);
  // Forward, up to half a spacing of lattice noise between outputs.
  CHECK(r.figure("max_backward_step") <= 0.5 * scene.fluid.spacing);
  CHECK(r.figure("fit_points") >= 10);
  // Ritter's ideal fluid (no bed friction, no vertical acceleration) is the upper bound; real and
  // SPH fronts are slower (Martin & Moyce's data: 0.6 to 0.9 of it). Measured here: 0.94 over 0.4 s.
  CHECK(r.figure("speed_ratio") > 0.5);
  CHECK(r.figure("speed_ratio") < 1.1);
  CHECK(r.figure("front_end") > 0.7);  // from a = 0.2 m; Ritter: 1.39 m at 0.3 s
}

TEST_CASE("hydrostatic validation: pressure grows with depth at the order of rho_0 g", "[validation]") {
  Scene scene = load("hydrostatic.json");
  // A shorter column, for time.
  scene.domain.max.y = 0.4;
  scene.blocks[0].max.y = 0.3;
  ValidationOptions o;
  o.time = 0.4;
  const ValidationReport r = run_validation(scene, ValidationKind::Hydrostatic, o);
  // The conservative force's equilibrium is dp/dd = rho_0 g in the bulk; the fit also takes the
  // layer on the floor, whose walls' share raises its pressure (measured: 2.19). Eq. 11 needs
  // twice the gradient ((p_i + p_j) / 2 halves it) and measured 4.6.
  CHECK(r.figure("slope_ratio") > 0.8);
  CHECK(r.figure("slope_ratio") < 3.0);
  CHECK(r.figure("interior_slope_ratio") > 0.8);
  CHECK(r.figure("interior_slope_ratio") < 2.0);
  CHECK(std::abs(r.figure("settle_rel")) < 0.1);
  CHECK(std::isfinite(r.figure("r2")));
}

TEST_CASE("still tank: liquid at rest stays at rest with the conservative pressure force", "[validation]") {
  // 0.4 s of the bundled still tank (2,000 particles, mu = 0.1) on the CPU reference. The
  // conservative force measured 0.2 J and 0.84 m/s at most; the paper's eq. 11 32 J and 5.7 m/s,
  // from energy its pressure force puts in (docs/design.md, "Four choices").
  ValidationOptions o;
  o.time = 0.4;
  Scene scene = load("still_tank.json");
  const ValidationReport calm = run_validation(scene, ValidationKind::StillTank, o);
  CHECK(calm.figure("ke_max") < 1.0);
  CHECK(calm.figure("max_speed_end") < 1.0);
  CHECK(calm.figure("density_noise_end") < 0.01);
  scene.fluid.pressure_force = PressureForce::Paper;
  const ValidationReport paper = run_validation(scene, ValidationKind::StillTank, o);
  CHECK(paper.figure("ke_end") > 10.0 * calm.figure("ke_end"));
}

TEST_CASE("accuracy sweep: finite metrics, zero error for the reference's own configuration", "[validation]") {
  const Scene scene = load("accuracy_dam_break.json");
  AccuracyOptions o;
  o.backends = {"cpu"};
  o.spacings = {0.04, 0.03};
  o.dt_factors = {0.4};
  o.time = 0.05;
  o.ref_spacing = 0.03;  // the sweep's own finest run is the reference: its error must be 0
  o.ref_dt_factor = 0.4;
  const AccuracyResult r = run_accuracy(scene, o);
  REQUIRE(r.rows.size() == 2);
  const AccuracyRow& coarse = r.rows[0];
  const AccuracyRow& same = r.rows[1];
  REQUIRE_FALSE(coarse.failed);
  REQUIRE_FALSE(same.failed);
  CHECK(same.surface_distance < 1e-12);
  CHECK(same.com_error < 1e-12);
  REQUIRE(same.position_rms.has_value());
  CHECK(*same.position_rms < 1e-12);
  CHECK(same.com_error_max < 1e-12);
  REQUIRE(same.position_rms_max.has_value());
  CHECK(*same.position_rms_max < 1e-12);
  CHECK_FALSE(coarse.position_rms.has_value());
  CHECK_FALSE(coarse.position_rms_max.has_value());
  CHECK(coarse.com_error_max >= coarse.com_error);
  CHECK(coarse.com_error_max > 0.0);
  CHECK(coarse.surface_distance > 1e-5);  // another spacing is another liquid
  CHECK(coarse.surface_distance < 0.03);
  for (const AccuracyRow* w : {&coarse, &same}) {
    CHECK(std::isfinite(w->density.mean));
    CHECK(w->density.max >= w->density.mean);
    CHECK(w->wall_per_sim_s > 0.0);
    CHECK(w->gpu_per_sim_s > 0.0);
    CHECK(w->steps == static_cast<std::uint64_t>(std::ceil(0.05 / w->dt - 1e-9)));
  }
  test::TempDir dir;
  write_accuracy_report(dir.path.string(), r);
  CHECK(std::filesystem::exists(dir.path / "accuracy.csv"));
  CHECK(std::filesystem::exists(dir.path / "accuracy.md"));
}
