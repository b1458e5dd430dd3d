// The measuring machinery of fluidsim accuracy and fluidsim validate (measure/validation.h):
// metrics on hand-made inputs with known answers, and short runs that must measure physics.
#include "validation.h"

#include "fluid/policy.h"
#include "fluid/scene.h"
#include "fluid/surface.h"
#include "fluid/terrain.h"
#include "temp_dir.h"

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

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
const std::string kDataDir = std::string(FLUID_SOURCE_DIR) + "/scenes/validation/data";

Particle at(double x, double y, double z, std::uint32_t id = 0) { return {glm::dvec3(x, y, z), id, glm::dvec3(0.0)}; }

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

TEST_CASE("validation scenes: the analysis from the name; the terrain scenes load", "[validation]") {
  CHECK(validation_kind_from_name("hydrostatic") == ValidationKind::Hydrostatic);
  CHECK(validation_kind_from_name("hydrostatic_flat_terrain") == ValidationKind::Hydrostatic);
  CHECK(validation_kind_from_name("hydrostatic_slope20") == ValidationKind::Hydrostatic);
  CHECK(validation_kind_from_name("dam_break_front") == ValidationKind::DamBreakFront);
  CHECK(validation_kind_from_name("still_tank") == ValidationKind::StillTank);
  CHECK(validation_kind_from_name("sloshing") == ValidationKind::Sloshing);
  CHECK(validation_kind_from_name("sloshing_tank") == ValidationKind::Sloshing);
  CHECK_FALSE(validation_kind_from_name("waterfall").has_value());
  for (const char* name : {"hydrostatic_flat_terrain.json", "hydrostatic_slope20.json"}) {
    const Scene scene = load(name);
    CHECK(validation_kind_from_name(scene.name) == ValidationKind::Hydrostatic);
    REQUIRE(scene.terrain.present());
    const HeightField f = build_height_field(scene);
    // Every seeded particle starts at least 0.45 spacing above the height map.
    for (const Particle& p : seed_particles(scene))
      CHECK(p.position.y - sample_height(f, p.position.x, p.position.z) > 0.45 * scene.fluid.spacing);
  }
}

TEST_CASE("published dam-break data: the Martin & Moyce file reads, its n^2 = 2 series", "[validation]") {
  const auto t = read_data_table(kDataDir + "/martin_moyce_1952_n2_2.csv");
  REQUIRE(t.size() == 25);
  for (const auto& row : t) REQUIRE(row.size() == 3);
  CHECK(t[0][0] == 0.832);
  CHECK(t[0][1] == 1.217);
  CHECK(t[0][2] == 2.25);
  CHECK(t[24][0] == 5.316);
  CHECK(t[24][1] == 6.717);
  CHECK(t[24][2] == 1.125);
  test::TempDir dir;
  const auto bad = (dir.path / "bad.csv").string();
  std::ofstream(bad) << "# comment\n1,2\n3,x\n";
  CHECK_THROWS_WITH(read_data_table(bad), Catch::Contains("bad.csv:3"));
  CHECK_THROWS(read_data_table((dir.path / "none.csv").string()));
}

TEST_CASE("front against the experiment: interpolation between outputs, range, far-wall cut", "[validation]") {
  // Z = T^2 sampled at T = 0, 1, 2, 3: linear interpolation gives 2.5 at T = 1.5 and 0.5 at 0.5.
  const std::vector<double> T = {0.0, 1.0, 2.0, 3.0}, Z = {0.0, 1.0, 4.0, 9.0};
  const FrontComparison c = compare_front(T, Z, {{0.5, 0.25}, {1.5, 2.5}, {2.0, 5.0}, {3.5, 1.0}}, 100.0);
  REQUIRE(c.T.size() == 3);  // T = 3.5 is past the run
  CHECK(c.Z_sph[0] == Approx(0.5));
  CHECK(c.Z_sph[1] == Approx(2.5));
  CHECK(c.Z_sph[2] == Approx(4.0));
  CHECK(c.max_rel_error == Approx(1.0));  // (0.5 - 0.25) / 0.25
  CHECK(c.mean_rel_error == Approx((1.0 + 0.0 + 0.2) / 3.0));
  // Points where the run's front is at the far wall (Z >= z_stop) are left out.
  const FrontComparison cut = compare_front(T, Z, {{0.5, 0.25}, {1.5, 2.5}, {2.0, 5.0}}, 3.0);
  CHECK(cut.T.size() == 2);
  CHECK(std::isnan(compare_front(T, Z, {{5.0, 1.0}}, 100.0).max_rel_error));
  // Against the real data: a front 3% ahead of the a = 2.25 in series at every output.
  std::vector<double> te, ze;
  for (const auto& row : read_data_table(kDataDir + "/martin_moyce_1952_n2_2.csv"))
    if (row[2] == 2.25) te.push_back(row[0]), ze.push_back(1.03 * row[1]);
  std::vector<std::pair<double, double>> data;
  for (std::size_t i = 0; i < te.size(); ++i) data.emplace_back(te[i], ze[i] / 1.03);
  const FrontComparison r = compare_front(te, ze, data, 1e9);
  CHECK(r.T.size() == 15);
  CHECK(r.max_rel_error == Approx(0.03));
  CHECK(r.mean_rel_error == Approx(0.03));
}

TEST_CASE("binned pressure: an exact hydrostatic field gives slope ratio 1 and no error", "[validation]") {
  const double rho0_g = 1000.0 * 9.81, s = 0.02;
  std::vector<double> d, p;
  // Lattice depths with a jitter inside each bin, several particles per bin.
  for (int j = 0; j < 25; ++j)
    for (int k = 0; k < 7; ++k) {
      const double depth = s * (j + 0.1 + 0.12 * k);
      d.push_back(depth), p.push_back(rho0_g * depth);
    }
  const BinnedPressure b = bin_pressure(d, p, s, rho0_g, 0.08);
  REQUIRE(b.depth.size() == 25);
  CHECK(b.count[0] == 7);
  CHECK(b.depth[3] == Approx(s * (3 + 0.1 + 0.36)));
  CHECK(b.slope_ratio == Approx(1.0).epsilon(1e-12));
  CHECK(b.intercept == Approx(0.0).margin(1e-6));
  CHECK(b.max_rel_error == Approx(0.0).margin(1e-12));
  // The floor layers 50% high raise the slope and the error; depths < 0 are left out.
  for (std::size_t i = 0; i < d.size(); ++i)
    if (d[i] >= 23 * s) p[i] *= 1.5;
  d.push_back(-0.01), p.push_back(1e6);
  const BinnedPressure f = bin_pressure(d, p, s, rho0_g, 0.08);
  CHECK(f.depth.size() == 25);
  CHECK(f.slope_ratio > 1.05);
  CHECK(f.max_rel_error == Approx(0.5));
}

TEST_CASE("on-wall count: the box's walls within 1e-7 m, the height map within its lift", "[validation]") {
  const Scene box = load("hydrostatic.json");
  const HeightField none;
  const std::vector<Particle> ps = {at(0.0, 0.3, 0.1), at(0.1, 0.3, 0.2 - 5e-8), at(0.1, 1e-7, 0.1),
                                    at(0.1, 0.3, 0.1), at(0.01, 0.01, 0.01),     at(0.2 - 2e-7, 0.3, 0.1)};
  const OnWall w = count_on_wall(ps, box, none, 0.0);
  CHECK(w.box == 3);
  CHECK(w.terrain == 0);
  CHECK(w.any == 3);
  CHECK(terrain_lift(none) == 0.0);

  const Scene slope = load("hydrostatic_slope20.json");
  const HeightField f = build_height_field(slope);
  const double eps = terrain_lift(f);
  CHECK(eps > 0.0);
  CHECK(eps < 1e-5);
  const double tan20 = std::tan(20.0 * std::numbers::pi / 180.0);
  const double g = 0.02 + tan20 * 0.1;  // the plane plus the slope at x = 0.1
  CHECK(sample_height(f, 0.1, 0.1) == Approx(g).margin(1e-6));
  const double gh = sample_height(f, 0.1, 0.1);
  const std::vector<Particle> qs = {at(0.1, gh + eps, 0.1), at(0.1, gh + 0.5 * eps, 0.1), at(0.1, gh + 3.0 * eps, 0.1),
                                    at(0.1, gh + 0.01, 0.1), at(0.0, 0.3, 0.1)};
  const OnWall t = count_on_wall(qs, slope, f, eps);
  CHECK(t.terrain == 2);
  CHECK(t.box == 1);
  CHECK(t.any == 3);
}

TEST_CASE("floor under the column, potential energy, height at the back wall", "[validation]") {
  const Scene box = load("hydrostatic.json");
  const HeightField none;
  CHECK(lowest_floor(box, none, seed_particles(box)) == box.domain.min.y);
  const Scene flat = load("hydrostatic_flat_terrain.json");
  CHECK(lowest_floor(flat, build_height_field(flat), seed_particles(flat)) == Approx(0.05).margin(1e-7));
  const Scene slope = load("hydrostatic_slope20.json");
  const HeightField f = build_height_field(slope);
  // The lowest texel centre (x = 0.0025) holds at the map's edge (clamp to edge).
  const double tan20 = std::tan(20.0 * std::numbers::pi / 180.0);
  CHECK(lowest_floor(slope, f, seed_particles(slope)) == Approx(0.02 + tan20 * 0.0025).margin(1e-6));
  CHECK(floor_height(slope, f, 0.1, 0.1) == Approx(0.02 + tan20 * 0.1).margin(1e-6));

  CHECK(potential_energy({at(0, 0.3, 0), at(0, 0.5, 0)}, 2.0, 10.0, 0.1) == Approx(2.0 * 10.0 * (0.2 + 0.4)));

  const Scene dam = load("dam_break_front.json");
  const double s = dam.fluid.spacing, h = dam.h();
  std::vector<Particle> ps;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 10; ++j) ps.push_back(at(s * (i + 0.5), s * (j + 0.5), 0.05));  // 0.2 m high by the wall
  for (int i = 0; i < 50; ++i) ps.push_back(at(0.5 + 0.01 * i, 0.45, 0.05));            // splash farther out
  CHECK(wall_column_height(ps, dam, 2.0 * h) == Approx(0.2));
  CHECK(wall_column_height({at(1.0, 0.1, 0.05)}, dam, 2.0 * h) == 0.0);
}

TEST_CASE("dam break validation: the front moves forward and within a factor of Ritter's speed", "[validation]") {
  const Scene scene = load("dam_break_front.json");
  ValidationOptions o;
  o.time = 0.3;
  o.data_dir = kDataDir;
  const ValidationReport r = run_validation(scene, ValidationKind::DamBreakFront, o);
  // Forward, up to half a spacing of lattice noise between outputs.
  CHECK(r.figure("max_backward_step") <= 0.5 * scene.fluid.spacing);
  CHECK(r.figure("fit_points") >= 10);
  // Ritter's ideal fluid (no bed friction, no vertical acceleration) is the upper bound; real and
  // SPH fronts are slower (Martin & Moyce's data: 0.6 to 0.9 of it). Over 1 s: 0.82 (docs/results.md).
  CHECK(r.figure("speed_ratio") > 0.5);
  CHECK(r.figure("speed_ratio") < 1.1);
  CHECK(r.figure("front_end") > 0.7);  // from a = 0.2 m; Ritter: 1.39 m at 0.3 s
  // Against Martin & Moyce's n^2 = 2 front: 0.3 s is T = 2.97, four of its points (T 0.83 to 2.55).
  CHECK(r.figure("front_exp_points") == 4);
  CHECK(r.figure("front_exp_T_max") == Approx(2.547));
  CHECK(std::isfinite(r.figure("front_Z_max_rel_error")));
  CHECK(r.figure("front_Z_mean_rel_error") <= r.figure("front_Z_max_rel_error"));
  // With the run's T shifted by the release delay (+0.175) the same four points, closer.
  CHECK(r.figure("front_exp_points_release_shifted") == 4);
  CHECK(r.figure("front_Z_max_rel_error_release_shifted") < r.figure("front_Z_max_rel_error"));
  // Against Koshizuka & Oka's (1996) n^2 = 2 computation with MPS, a published incompressible
  // particle method: all 17 of its points (T 0.23 to 2.94). Measured: max 0.049, mean 0.019.
  CHECK(r.figure("front_mps_points") == 17);
  CHECK(r.figure("front_mps_max_rel_error") < 0.07);
  CHECK(r.figure("front_mps_mean_rel_error") < 0.03);
  // Their experiment, 7 points to T = 2.72; that MPS front leads it by up to 20% (the data's own figure).
  CHECK(r.figure("front_ko_exp_points") == 7);
  CHECK(std::isfinite(r.figure("front_ko_exp_max_rel_error")));
  CHECK(r.figure("mps_vs_ko_exp_max_rel_error") > 0.1);
  // The column drains: the height at the back wall is below the initial 0.4 m.
  CHECK(r.figure("wall_height_end") > 0.0);
  CHECK(r.figure("wall_height_end_rel") < 1.0);
  REQUIRE(r.extra_files.size() == 2);
  CHECK(r.extra_files[0].first == "experiment.csv");
  CHECK(r.extra_files[1].first == "koshizuka_oka.csv");
  // Without the data the comparison is NaN, the rest as before.
  o.data_dir.clear();
  o.time = 0.05;
  const ValidationReport bare = run_validation(scene, ValidationKind::DamBreakFront, o);
  CHECK(std::isnan(bare.figure("front_Z_max_rel_error")));
  CHECK(bare.figure("front_exp_points") == 0);
  CHECK(std::isnan(bare.figure("front_mps_max_rel_error")));
  CHECK(bare.extra_files.empty());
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
  CHECK(std::isfinite(r.figure("binned_slope_ratio")));
  CHECK(std::isfinite(r.figure("ke_over_pe")));
  CHECK(r.figure("pe_column") > 0.0);
  CHECK(r.figure("y_base") == 0.0);
  CHECK(r.figure("on_terrain") == 0);
  // The profile pools the outputs of the last quarter, 0.3 to 0.4 s at the scene's 0.01 s.
  CHECK(r.figure("pooled_outputs") == 11);
  // Each output's own slope from half the run on (0.2 s, shorter than kSnapshotSlopesFrom): 21
  // outputs.
  CHECK(r.figure("snapshot_outputs") == 21);
  CHECK(r.figure("snapshot_slope_min") <= r.figure("snapshot_slope_max"));
  CHECK(r.figure("snapshot_slope_min") > 0.5);
  CHECK(r.figure("snapshot_slope_max") < 2.0);
  CHECK(r.figure("snapshot_slope_worst") ==
        Approx(std::max(1.0 - r.figure("snapshot_slope_min"), r.figure("snapshot_slope_max") - 1.0)));
  // And their series, a row per output after the header.
  REQUIRE(r.extra_files.size() == 1);
  CHECK(r.extra_files[0].first == "snapshot_slopes.csv");
  CHECK(std::count(r.extra_files[0].second.begin(), r.extra_files[0].second.end(), '\n') == 22);
}

TEST_CASE("hydrostatic column: pressure within 2% of rho_0 g d, at rest, off the walls", "[validation]") {
  // The bundled 0.6 m column over 1 s on the CPU reference (docs/results.md, "Physical validation"; measured: binned
  // slope 1.009, kinetic energy 8e-6 of the potential energy, no particle on a wall).
  const Scene scene = load("hydrostatic.json");
  const ValidationReport r = run_validation(scene, ValidationKind::Hydrostatic, {});
  CHECK(r.figure("pooled_outputs") == 26);
  CHECK(std::abs(r.figure("binned_slope_ratio") - 1.0) < 0.02);
  CHECK(std::abs(r.figure("interior_slope_ratio") - 1.0) < 0.03);
  CHECK(r.figure("ke_over_pe") < 1e-3);
  CHECK(r.figure("on_wall") == 0);
}

TEST_CASE("hydrostatic validation over a flat height map: the base is the map, figures finite", "[validation]") {
  // 0.2 s of the bundled scene: the figures exist and are measured from the map's plane.
  const Scene scene = load("hydrostatic_flat_terrain.json");
  ValidationOptions o;
  o.time = 0.2;
  const ValidationReport r = run_validation(scene, ValidationKind::Hydrostatic, o);
  CHECK(r.figure("y_base") == Approx(0.05).margin(1e-7));
  // m g (y - 0.05) over the seeded 2,000 particles, centroid 0.2 m above the base less the
  // seeding's hydrostatic settling (policy.cpp: |g| H^2 / (3 k) = 0.5 mm for H = 0.4 m).
  const double settled = 0.2 - 9.81 * 0.4 * 0.4 / (3.0 * scene.fluid.stiffness);
  CHECK(r.figure("pe_column") == Approx(2000 * scene.particle_mass() * 9.81 * settled).epsilon(2e-4));
  CHECK(std::isfinite(r.figure("binned_slope_ratio")));
  CHECK(r.figure("binned_slope_ratio") > 0.0);
  CHECK(std::isfinite(r.figure("max_rel_error")));
  CHECK(std::isfinite(r.figure("ke_over_pe")));
  CHECK(r.figure("on_wall") >= r.figure("on_terrain"));
  CHECK(r.figure("on_wall") <= 2000);
}

TEST_CASE("still tank: liquid at rest stays at rest with the conservative pressure force", "[validation]") {
  // The bundled still tank (2,000 particles, mu = 0.1) on the CPU reference. Over 1 s its kinetic
  // energy stays below 1e-3 of the column's potential energy (measured 2.7e-4); without the
  // artificial viscosity the boundary pressure pumps it up (measured 0.18 J, 1.2e-2, growing).
  // The paper's eq. 11 gains far more, from energy its pressure force puts in (docs/design.md,
  // "Four choices").
  Scene scene = load("still_tank.json");
  const ValidationReport calm = run_validation(scene, ValidationKind::StillTank, {});
  CHECK(calm.figure("ke_over_pe") < 1e-3);
  CHECK(calm.figure("max_speed_end") < 0.3);
  CHECK(calm.figure("density_noise_end") < 0.002);
  CHECK(calm.figure("ke_over_pe") == Approx(calm.figure("ke_end") / calm.figure("pe_column")));
  CHECK(calm.figure("on_terrain") == 0);
  // The target (below 1e-4 of the potential energy at the end) is DFSPH's to meet: WCSPH's
  // verdict is a miss.
  CHECK(calm.checks.size() == 2);
  CHECK_FALSE(calm.passed());
  Scene undamped = scene;
  undamped.fluid.artificial_viscosity = 0.0;
  const ValidationReport loud = run_validation(undamped, ValidationKind::StillTank, {});
  CHECK(loud.figure("ke_end") > 5.0 * calm.figure("ke_end"));
  // Both without the artificial viscosity (which tames eq. 11 too): the paper's pressure force
  // within 0.4 s gains more than five times what the conservative one does in 1 s (measured:
  // 1.7 J and 0.18 J).
  ValidationOptions o;
  o.time = 0.4;
  undamped.fluid.pressure_force = PressureForce::Paper;
  const ValidationReport paper = run_validation(undamped, ValidationKind::StillTank, o);
  CHECK(paper.figure("ke_end") > 5.0 * loud.figure("ke_end"));
}

TEST_CASE("sloshing: the first mode's period from theory, and measured on synthetic signals", "[validation]") {
  // omega^2 = g k tanh(k H), k = pi / L: deep water T = sqrt(4 pi L / g), shallow T = 2 L / sqrt(g H).
  CHECK(sloshing_period(9.81, 1.0, 100.0) == Approx(std::sqrt(4.0 * std::numbers::pi / 9.81)).epsilon(1e-12));
  CHECK(sloshing_period(9.81, 1.0, 1e-4) == Approx(2.0 / std::sqrt(9.81 * 1e-4)).epsilon(1e-6));
  CHECK(sloshing_period(9.81, 1.0, 0.5) == Approx(1.181816).epsilon(1e-6));
  // A damped sinusoid about an offset, a twentieth of its amplitude at 1.81 times its frequency
  // (the third mode's ratio in the scene's tank, kH = pi / 2), noise, sampled as the scene's
  // outputs: the fit within 0.2% of the true period, its damping and offset too; the crossings
  // within 1%.
  const double T = 1.1817, w = 2.0 * std::numbers::pi / T, lam = 0.2, c = 0.003, A = 0.016;
  std::vector<double> t, y;
  std::uint32_t seed = 12345;
  const auto noise = [&seed] {  // uniform in [-1, 1], a fixed linear congruential sequence
    seed = seed * 1664525u + 1013904223u;
    return static_cast<double>(seed >> 8) / static_cast<double>(1u << 23) - 1.0;
  };
  for (int i = 0; i <= 300; ++i) {
    const double ti = 0.01 * i;
    t.push_back(ti);
    y.push_back(c + A * std::exp(-lam * ti) * std::cos(w * ti + 2.0) +
                A / 20.0 * std::exp(-lam * ti) * std::cos(1.81 * w * ti) + 2e-4 * noise());
  }
  const PeriodEstimate e = measure_period(t, y, c);
  CHECK(e.period_fit == Approx(T).epsilon(2e-3));
  CHECK(e.period_crossings == Approx(T).epsilon(1e-2));
  CHECK(e.crossings == 5);
  CHECK(e.lambda == Approx(lam).margin(0.02));
  CHECK(e.c == Approx(c).margin(2e-4));
  CHECK(e.r2 > 0.9);
  CHECK(e.value(1.234) == Approx(e.c + std::exp(-e.lambda * 1.234) *
                                           (e.a * std::cos(e.omega * 1.234) + e.b * std::sin(e.omega * 1.234))));
  // A pure sinusoid: exact to the fit's tolerance; crossings at the samples' interpolation.
  std::vector<double> pure;
  for (double ti : t) pure.push_back(std::sin(w * ti + 0.3));
  const PeriodEstimate p = measure_period(t, pure, 0.0);
  CHECK(p.period_fit == Approx(T).epsilon(1e-6));
  CHECK(p.lambda == Approx(0.0).margin(1e-6));
  CHECK(p.amplitude == Approx(1.0).epsilon(1e-6));
  CHECK(p.period_crossings == Approx(T).epsilon(1e-3));
  // Noise that flips the sign near the mean adds no crossing: spikes of +-0.05 right after each
  // crossing of a unit sinusoid (inside the 20% band) leave the count and the period.
  std::vector<double> spiky = pure;
  for (std::size_t i = 1; i + 1 < spiky.size(); ++i)
    if ((pure[i - 1] < 0.0) != (pure[i] < 0.0)) spiky[i + 1] = pure[i] < 0.0 ? 0.05 : -0.05;
  const PeriodEstimate q = measure_period(t, spiky, 0.0);
  CHECK(q.crossings == p.crossings);
  CHECK(q.period_crossings == Approx(T).epsilon(0.02));
  // Without a start from the crossings (under 3: less than a period of record), the fit scans.
  std::vector<double> ts(t.begin(), t.begin() + 100), ys(pure.begin(), pure.begin() + 100);
  const PeriodEstimate s = measure_period(ts, ys, 0.0);
  CHECK(std::isnan(s.period_crossings));
  CHECK(s.period_fit == Approx(T).epsilon(1e-4));
  // Too few samples: nothing measured.
  CHECK(std::isnan(measure_period({0.0, 0.1, 0.2}, {0.0, 1.0, 0.0}, 0.0).period_fit));
}

TEST_CASE("sloshing validation: a coarse tank's first mode near linear theory's period", "[validation]") {
  // tests/data/sloshing_coarse.json: the bundled tank (L = 1 m, H = 0.5 m) at spacing 0.04 m,
  // 1,248 particles, released from a step of one spacing, 2.5 s on the CPU reference (about 7 s).
  // Measured: 1.1850 s against 1.1818 s (+0.27%), 4 crossings, R^2 0.9975. The bundled scene at
  // 0.02 m reads 4.9% short (docs/results.md, "Physical validation"): this bounds the estimator
  // on a real run and catches a change of the physics' period, not the 1% target.
  const Scene scene = load_scene(std::string(FLUID_SOURCE_DIR) + "/tests/data/sloshing_coarse.json");
  REQUIRE(validation_kind_from_name(scene.name) == ValidationKind::Sloshing);
  const ValidationReport rep = run_validation(scene, ValidationKind::Sloshing, {});
  CHECK(rep.figure("period_theory") == Approx(sloshing_period(9.81, 1.0, rep.figure("depth"))));
  CHECK(rep.figure("depth") == Approx(0.4992).epsilon(1e-3));
  CHECK(std::abs(rep.figure("period_error")) < 0.02);
  CHECK(std::abs(rep.figure("period_crossings_error")) < 0.02);
  CHECK(rep.figure("crossings") >= 4);
  CHECK(rep.figure("fit_r2") > 0.99);
  CHECK(rep.figure("damping") > 0.0);
  CHECK(rep.figure("ka") < 0.2);
  CHECK(rep.csv_rows.size() == 251);
  // Its one target, the period within 1% of linear theory, with its verdict.
  REQUIRE(rep.checks.size() == 1);
  CHECK(rep.checks[0].figure == "period_error");
  CHECK(rep.checks[0].value == rep.figure("period_error"));
  CHECK(rep.passed());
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

TEST_CASE("accuracy sweep: both solvers against one reference, each at its own step bound", "[validation][dfsph]") {
  const Scene scene = load("accuracy_dam_break.json");
  AccuracyOptions o;
  o.backends = {"cpu"};
  o.solvers = {Solver::Wcsph, Solver::Dfsph};
  o.spacings = {0.04};
  o.dt_factors = {1.0};
  o.time = 0.05;
  o.ref_spacing = 0.03;
  o.ref_dt_factor = 1.0;
  o.ref_solver = Solver::Dfsph;
  const AccuracyResult r = run_accuracy(scene, o);
  CHECK(r.reference.solver == Solver::Dfsph);
  REQUIRE(r.rows.size() == 2);
  const AccuracyRow& w = r.rows[0];
  const AccuracyRow& d = r.rows[1];
  CHECK(w.solver == Solver::Wcsph);
  CHECK(d.solver == Solver::Dfsph);
  // Each at its solver's bound at rest: WCSPH's here h / c_s (2.53 ms), DFSPH's the force bound
  // sqrt(eta l / |g|) (1.43 ms).
  Scene ws = scene, ds = scene;
  ws.fluid.spacing = ds.fluid.spacing = 0.04;
  ds.fluid.solver = Solver::Dfsph;
  CHECK(w.dt == Approx(step_bound(ws)).epsilon(1e-12));
  CHECK(d.dt == Approx(dt_bounds(ds).dt()).epsilon(1e-12));
  CHECK(d.dt != Approx(w.dt).epsilon(0.01));
  for (const AccuracyRow* row : {&w, &d}) {
    REQUIRE_FALSE(row->failed);
    CHECK(row->surface_distance > 1e-5);
    CHECK(row->surface_distance < 0.03);
    CHECK(std::isfinite(row->com_error));
  }
  test::TempDir dir;
  write_accuracy_report(dir.path.string(), r);
  std::ifstream csv(dir.path / "accuracy.csv");
  std::string header, ref, first, second;
  std::getline(csv, header), std::getline(csv, ref), std::getline(csv, first), std::getline(csv, second);
  CHECK(header.rfind("backend,solver,", 0) == 0);
  CHECK(ref.rfind("reference,dfsph,", 0) == 0);
  CHECK(first.rfind("cpu,wcsph,", 0) == 0);
  CHECK(second.rfind("cpu,dfsph,", 0) == 0);
}
