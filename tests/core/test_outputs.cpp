// test_outputs.cpp - PLY round trip and layout, stats.csv, compute_stats and summary.json.
#include "fluid/outputs.h"
#include "fluid/atomic_file.h"

#include "temp_dir.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using fluid::test::TempDir;

fluid::Snapshot sample_snapshot(std::size_t n) {
  fluid::Snapshot s;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (std::size_t i = 0; i < n; ++i) {
    fluid::Particle p;
    p.id = static_cast<std::uint32_t>(i);
    p.position = {u(rng), u(rng), u(rng)};
    p.velocity = {u(rng), u(rng), u(rng)};
    s.particles.push_back(p);
    s.density.push_back(1000.0 + u(rng));
    s.pressure.push_back(u(rng) * 1e3);
  }
  return s;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string kPlyHeader =
    "ply\n"
    "format binary_little_endian 1.0\n"
    "element vertex 5\n"
    "property float x\n"
    "property float y\n"
    "property float z\n"
    "property float vx\n"
    "property float vy\n"
    "property float vz\n"
    "property float density\n"
    "property float pressure\n"
    "end_header\n";

}  // namespace

TEST_CASE("PLY snapshots round-trip as floats", "[outputs]") {
  TempDir dir;
  const std::string path = (dir.path / "frame.ply").string();
  const fluid::Snapshot s = sample_snapshot(5000);  // more than one write chunk
  fluid::write_ply(path, s);
  CHECK_FALSE(fs::exists(fluid::temp_path_for(path)));

  const fluid::Snapshot r = fluid::read_ply(path);
  REQUIRE(r.particles.size() == s.particles.size());
  REQUIRE(r.density.size() == s.particles.size());
  REQUIRE(r.pressure.size() == s.particles.size());
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      REQUIRE(static_cast<float>(r.particles[i].position[a]) == static_cast<float>(s.particles[i].position[a]));
      REQUIRE(static_cast<float>(r.particles[i].velocity[a]) == static_cast<float>(s.particles[i].velocity[a]));
    }
    REQUIRE(static_cast<float>(r.density[i]) == static_cast<float>(s.density[i]));
    REQUIRE(static_cast<float>(r.pressure[i]) == static_cast<float>(s.pressure[i]));
    REQUIRE(r.particles[i].id == i);
  }
}

TEST_CASE("PLY header is text with the expected properties and the body is N * 32 bytes", "[outputs]") {
  TempDir dir;
  const fs::path path = dir.path / "frame.ply";
  fluid::Snapshot s = sample_snapshot(5);
  s.particles[0].position = {1.0, -2.0, 0.5};
  fluid::write_ply(path.string(), s);

  const std::string bytes = read_all(path);
  REQUIRE(bytes.size() == kPlyHeader.size() + 5 * 32);
  CHECK(bytes.substr(0, kPlyHeader.size()) == kPlyHeader);
  CHECK(fs::file_size(path) == kPlyHeader.size() + 5 * 32);
  // 1.0f little-endian is 00 00 80 3f.
  const std::string first = bytes.substr(kPlyHeader.size(), 4);
  CHECK(first == std::string("\x00\x00\x80\x3f", 4));

  // An empty snapshot is a valid file too.
  fluid::write_ply(path.string(), fluid::Snapshot{});
  CHECK(fluid::read_ply(path.string()).particles.empty());
}

TEST_CASE("PLY without density and pressure writes zeros", "[outputs]") {
  TempDir dir;
  const std::string path = (dir.path / "frame.ply").string();
  fluid::Snapshot s = sample_snapshot(3);
  s.density.clear();
  s.pressure.clear();
  fluid::write_ply(path, s);
  const fluid::Snapshot r = fluid::read_ply(path);
  CHECK(r.density == std::vector<double>(3, 0.0));
  s.density.resize(2);
  CHECK_THROWS(fluid::write_ply(path, s));
}

TEST_CASE("read_ply rejects other files", "[outputs]") {
  TempDir dir;
  const fs::path path = dir.path / "bad.ply";
  CHECK_THROWS_WITH(fluid::read_ply(path.string()), Catch::Contains(path.string()));

  fluid::write_ply(path.string(), sample_snapshot(5));
  const std::string good = read_all(path);
  auto write = [&](const std::string& text) { std::ofstream(path, std::ios::binary) << text; };

  write(good.substr(0, good.size() - 1));
  CHECK_THROWS_WITH(fluid::read_ply(path.string()), Catch::Contains("bytes"));
  write(good + "x");
  CHECK_THROWS_AS(fluid::read_ply(path.string()), std::runtime_error);

  std::string ascii = good;
  ascii.replace(ascii.find("binary_little_endian"), 20, "ascii");
  write(ascii);
  CHECK_THROWS_WITH(fluid::read_ply(path.string()), Catch::Contains("format"));

  std::string props = good;
  props.replace(props.find("property float vx"), 17, "property double v");
  write(props);
  CHECK_THROWS_WITH(fluid::read_ply(path.string()), Catch::Contains("property float vx"));

  write("not a ply file");
  CHECK_THROWS_AS(fluid::read_ply(path.string()), std::runtime_error);
}

TEST_CASE("stats.csv has the header and round-trippable rows", "[outputs]") {
  TempDir dir;
  const fs::path path = dir.path / "stats.csv";
  fluid::StatsRow row;
  row.step = 123;
  row.time = 0.1 + 0.2;
  row.dt = 1.0 / 3.0 * 1e-4;
  row.kinetic_energy = 12.5;
  row.max_speed = 3.25;
  row.min = {-1.0, 0.0, 1e-7};
  row.max = {2.0, 3.0, 4.0};
  row.min_clearance = 0.015;
  row.penetrations = 2;
  row.density_error_mean = 4e-4;
  row.density_error_max = 0.0125;
  row.iterations_divergence = 1;
  row.iterations_density = 3;
  row.dt_bound = FLUID_DT_CFL;
  {
    fluid::StatsCsv csv(path.string());
    csv.write(row);
    // Flushed per row: readable before the writer closes.
    const std::string now = read_all(path);
    CHECK(std::count(now.begin(), now.end(), '\n') == 2);
  }
  std::ifstream in(path);
  std::string header, line, extra;
  REQUIRE(std::getline(in, header));
  CHECK(header ==
        "step,time_s,dt_s,kinetic_energy_J,max_speed_m_s,min_x_m,min_y_m,min_z_m,max_x_m,max_y_m,max_z_m,"
        "min_clearance_m,penetrations,density_error_mean,density_error_max,iterations_divergence,iterations_density,"
        "dt_bound");
  REQUIRE(std::getline(in, line));
  CHECK_FALSE(std::getline(in, extra));

  std::vector<std::string> cols;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) cols.push_back(c);
  REQUIRE(cols.size() == 18);
  CHECK(cols[0] == "123");
  const double expect[11] = {row.time, row.dt, 12.5, 3.25, -1.0, 0.0, 1e-7, 2.0, 3.0, 4.0, 0.015};
  for (int i = 0; i < 11; ++i) CHECK(std::strtod(cols[static_cast<std::size_t>(i) + 1].c_str(), nullptr) == expect[i]);
  CHECK(cols[12] == "2");
  CHECK(std::strtod(cols[13].c_str(), nullptr) == 4e-4);
  CHECK(std::strtod(cols[14].c_str(), nullptr) == 0.0125);
  CHECK(cols[15] == "1");
  CHECK(cols[16] == "3");
  CHECK(cols[17] == "cfl");

  CHECK_THROWS(fluid::StatsCsv((dir.path / "no_dir" / "stats.csv").string()));
}

TEST_CASE("compute_stats on a hand-made snapshot", "[outputs]") {
  fluid::Snapshot s;
  fluid::Particle a, b, c, d;
  a.position = {0, 0, 0};
  a.velocity = {1, 0, 0};
  b.position = {1, 2, -1};
  b.velocity = {0, 3, 4};  // |v| = 5
  c.position = {std::nan(""), 0, 0};
  c.velocity = {100, 0, 0};
  d.position = {50, 50, 50};
  d.velocity = {0, std::numeric_limits<double>::infinity(), 0};
  s.particles = {a, b, c, d};

  const fluid::StatsRow r = fluid::compute_stats(s, 2.0, 7, 0.5, 1e-3);
  CHECK(r.step == 7);
  CHECK(r.time == 0.5);
  CHECK(r.dt == 1e-3);
  CHECK(r.nan_count == 2);
  CHECK(r.kinetic_energy == Approx(0.5 * 2.0 * (1.0 + 25.0)));
  CHECK(r.max_speed == Approx(5.0));
  CHECK(r.min == glm::dvec3(0, 0, -1));
  CHECK(r.max == glm::dvec3(1, 2, 0));
  // Without a map, clearance is above the floor plane.
  CHECK(r.min_clearance == 0.0);  // a rests on y = 0
  CHECK(r.penetrations == 0);
  CHECK(fluid::compute_stats(s, 2.0, 7, 0.5, 1e-3, nullptr, 1.0).penetrations == 1);
  // With a map: a flat field at height 1.5 leaves a (y = 0) and b (y = 2) at -1.5 and 0.5.
  fluid::HeightField f;
  f.min = {-10, -10};
  f.max = {60, 60};
  f.nx = f.nz = 2;
  f.height.assign(4, 1.5f);
  f.normal.assign(4, glm::vec3(0, 1, 0));
  const fluid::StatsRow t = fluid::compute_stats(s, 2.0, 7, 0.5, 1e-3, &f);
  CHECK(t.min_clearance == Approx(-1.5));
  CHECK(t.penetrations == 1);

  fluid::Snapshot bad;
  bad.particles = {c, d};
  const fluid::StatsRow z = fluid::compute_stats(bad, 1.0, 0, 0, 0);
  CHECK(z.nan_count == 2);
  CHECK(z.kinetic_energy == 0);
  CHECK(z.max_speed == 0);
  CHECK(z.min == glm::dvec3(0));
  CHECK(z.max == glm::dvec3(0));
}

TEST_CASE("summary.json has every key", "[outputs]") {
  TempDir dir;
  const fs::path path = dir.path / "summary.json";
  fluid::RunSummary s;
  s.scene = "dam_break";
  s.backend = "cpu";
  s.device = "test cpu";
  s.particles = 1000;
  s.steps = 200;
  s.simulated_time = 0.02;
  s.wall_time = 0.5;
  s.passes = {{"grid_clear", 2.0, 4}, {"density", 10.0, 5}, {"forces", 0.0, 0}};
  s.max_speed = 1.25;
  s.nan_count = 3;
  fluid::write_summary_json(path.string(), s);
  CHECK_FALSE(fs::exists(fluid::temp_path_for(path.string())));

  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(read_all(path));
  for (const char* key : {"scene", "backend", "device", "particles", "steps", "simulated_time_s", "wall_time_s",
                          "ns_per_particle_step", "pass_ms", "max_speed", "nan_count"})
    CHECK(j.contains(key));
  CHECK(j["scene"] == "dam_break");
  CHECK(j["backend"] == "cpu");
  CHECK(j["device"] == "test cpu");
  CHECK(j["particles"] == 1000);
  CHECK(j["steps"] == 200);
  CHECK(j["simulated_time_s"].get<double>() == 0.02);
  CHECK(j["wall_time_s"].get<double>() == 0.5);
  CHECK(j["ns_per_particle_step"].get<double>() == Approx(0.5 / (1000.0 * 200.0) * 1e9));
  CHECK(j["max_speed"].get<double>() == 1.25);
  CHECK(j["nan_count"] == 3);

  const auto& p = j["pass_ms"];
  REQUIRE(p.is_object());
  std::vector<std::string> names;
  for (auto it = p.begin(); it != p.end(); ++it) names.push_back(it.key());
  // A pass that never ran (forces, 0 runs) is left out.
  CHECK(names == std::vector<std::string>{"grid_clear", "density"});
  CHECK(p["grid_clear"].get<double>() == 0.5);
  CHECK(p["density"].get<double>() == 2.0);

  s.steps = 0;
  fluid::write_summary_json(path.string(), s);
  CHECK(nlohmann::json::parse(read_all(path))["ns_per_particle_step"].get<double>() == 0.0);
}

TEST_CASE("the largest cluster of particles linked within a distance", "[outputs]") {
  std::vector<fluid::Particle> ps;
  const auto add = [&](double x, double y, double z) {
    fluid::Particle p;
    p.position = {x, y, z};
    p.id = static_cast<std::uint32_t>(ps.size());
    ps.push_back(p);
  };
  // A chain of 10 a spacing apart (each linked only to the next), a clump of 5 far off, a lone one.
  for (int i = 0; i < 10; ++i) add(0.02 * i, 0.1, 0.1);
  for (int i = 0; i < 5; ++i) add(1.0 + 0.01 * i, 1.0, 1.0);
  add(-3.0, 0.0, 0.0);
  CHECK(fluid::largest_cluster_share(ps, 0.025) == Approx(10.0 / 16.0));
  // Linked within less than the chain's spacing: the clump is the largest.
  CHECK(fluid::largest_cluster_share(ps, 0.015) == Approx(5.0 / 16.0));
  // A non-finite particle is left out of the count.
  add(std::nan(""), 0.0, 0.0);
  CHECK(fluid::largest_cluster_share(ps, 0.025) == Approx(10.0 / 16.0));
  CHECK(fluid::largest_cluster_share({}, 0.025) == 0.0);
}
