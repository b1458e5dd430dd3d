// Whole runs through the runner that fluidsim uses: step counts, output times, blow-up stops.
#include "fluid/backends.h"
#include "fluid/outputs.h"
#include "fluid/policy.h"
#include "fluid/runner.h"
#include "test_util.h"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <regex>
#include <sstream>

using namespace fluid;
using namespace fluid::test;

namespace {

std::size_t csv_rows(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) n += !line.empty();
  return n - 1;  // the header
}

}  // namespace

TEST_CASE("a fixed step takes the same number of steps and outputs on both backends", "[runner]") {
  Scene scene = small_dam_break();
  scene.time.duration = 0.01;  // 40 steps of 2.5e-4 s (a float dt would make it 41 on the device)
  scene.output.every = 0.0025;
  const auto particles = seed_particles(scene);
  for (const std::string name : {"cpu", "vulkan"}) {
    SECTION(name) {
      auto b = make_backend(name, build_plan(scene, static_cast<std::uint32_t>(particles.size())), {true, -1});
      b->set_state(initial_state(particles));
      const std::string dir = (std::filesystem::temp_directory_path() / ("fluid_runner_" + name)).string();
      RunConfig config;
      config.out_dir = dir;
      const RunSummary s = run_simulation(*b, config);
      CHECK(s.steps == 40);
      CHECK(s.simulated_time == Approx(0.01).epsilon(1e-12));
      CHECK(csv_rows(dir + "/stats.csv") == 5);  // t = 0 and every 0.0025 s
      CHECK(std::filesystem::exists(dir + "/particles_00004.ply"));
      CHECK_FALSE(std::filesystem::exists(dir + "/particles_00005.ply"));
      CHECK(std::filesystem::exists(dir + "/summary.json"));
    }
  }
}

TEST_CASE("a run with surface output writes a closed mesh per output", "[runner][surface]") {
  Scene scene = small_dam_break();
  scene.time.duration = 0.02;
  scene.output.every = 0.01;
  scene.output.surface = true;
  const auto particles = seed_particles(scene);
  CpuBackend cpu(build_plan(scene, static_cast<std::uint32_t>(particles.size())));
  cpu.set_state(initial_state(particles));
  const std::string dir = (std::filesystem::temp_directory_path() / "fluid_runner_surface").string();
  RunConfig config;
  config.out_dir = dir;
  run_simulation(cpu, config);
  for (const char* stem : {"/surface_00000", "/surface_00001", "/surface_00002"}) {
    REQUIRE(std::filesystem::exists(dir + stem + ".obj"));
    REQUIRE(std::filesystem::exists(dir + stem + ".ply"));
  }
  CHECK_FALSE(std::filesystem::exists(dir + "/surface_00003.obj"));
  // The last one: every edge shared by exactly two triangles.
  std::ifstream in(dir + "/surface_00002.obj");
  std::map<std::pair<long, long>, int> edges;
  std::size_t triangles = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("f ", 0) != 0) continue;
    std::istringstream ss(line.substr(2));
    long v[3];
    for (long& x : v) {
      std::string tok;
      ss >> tok;
      x = std::stol(tok.substr(0, tok.find('/')));
    }
    ++triangles;
    for (int e = 0; e < 3; ++e) ++edges[{std::min(v[e], v[(e + 1) % 3]), std::max(v[e], v[(e + 1) % 3])}];
  }
  CHECK(triangles > 1000);
  std::size_t open = 0;
  for (const auto& [edge, n] : edges) open += n != 2;
  CHECK(open == 0);
}

TEST_CASE("adaptive steps on Vulkan follow the CPU reference's", "[runner][vulkan]") {
  Scene scene = small_dam_break();
  scene.time.dt.reset();  // the device computes dt from its own maxima
  scene.time.cfl = 0.4;
  const auto particles = seed_particles(scene);
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(particles.size()));
  CpuBackend cpu(plan);
  auto vk = make_backend("vulkan", plan, {true, -1});
  cpu.set_state(initial_state(particles));
  vk->set_state(initial_state(particles));
  double t_cpu = 0.0, t_vk = 0.0;
  for (int i = 0; i < 200; ++i) {
    const StepScalars a = cpu.step(), b = vk->step();
    // The two runs drift apart slowly (float against double), and the maximum over particles
    // picks the most sensitive one: |v|max within 1% over 200 steps (measured 0.13%). Then
    // dt = cfl h / (c_s + |v|max) moves by at most 1% of |v|max / (c_s + |v|max): 1e-3.
    REQUIRE(b.dt == Approx(a.dt).epsilon(1e-3));
    REQUIRE(b.max_speed == Approx(a.max_speed).epsilon(1e-2).margin(1e-6));
    t_cpu += a.dt, t_vk += b.dt;
  }
  CHECK(t_vk == Approx(t_cpu).epsilon(1e-3));
  CHECK(t_cpu > 200 * 1e-4);  // adaptive: well above a stiff fixed step
}

TEST_CASE("a run that blows up stops with the step, and keeps what it wrote", "[runner]") {
  Scene scene = load_scene(FLUID_SOURCE_DIR "/tests/data/blow_up.json");
  const auto particles = seed_particles(scene);
  CpuBackend cpu(build_plan(scene, static_cast<std::uint32_t>(particles.size())));
  cpu.set_state(initial_state(particles));
  const std::string dir = (std::filesystem::temp_directory_path() / "fluid_runner_blowup").string();
  RunConfig config;
  config.out_dir = dir;
  // The step, the particle (id and position) and the quantity against its bound.
  REQUIRE_THROWS_MATCHES(run_simulation(cpu, config), std::runtime_error,
                         Catch::Matchers::Predicate<std::runtime_error>(
                             [](const std::runtime_error& e) {
                               const std::string m = e.what();
                               return std::regex_search(
                                   m, std::regex("blew up at step [0-9]+ \\(t = [0-9.]+ s\\): particle [0-9]+ at "
                                                 "\\([-0-9.e+]+, [-0-9.e+]+, [-0-9.e+]+\\) has speed [0-9.e+]+ m/s, "
                                                 "over the scene's limit [0-9.e+]+ m/s"));
                             },
                             "names the step, the particle and its speed over the limit"));
  CHECK(csv_rows(dir + "/stats.csv") >= 2);  // t = 0 and the failing step
  CHECK_FALSE(std::filesystem::exists(dir + "/summary.json"));
  for (const auto& e : std::filesystem::directory_iterator(dir)) CHECK(e.path().extension() != ".tmp");
}

TEST_CASE("the blow-up check names the particle and the quantity", "[runner]") {
  const Scene scene = unit_box_scene();
  const auto particles = seed_particles(scene);
  CpuBackend cpu(build_plan(scene, static_cast<std::uint32_t>(particles.size())));
  cpu.set_state(initial_state(particles));
  cpu.run_passes(0, cpu.plan().pass_index("density") + 1);
  State st = cpu.get_state();
  Snapshot snap{st.sorted, st.density, st.pressure, st.step};
  snap.particles.resize(st.step.n_active), snap.density.resize(st.step.n_active);
  REQUIRE_FALSE(find_blow_up(snap, scene).has_value());  // the seeded block is sane

  Snapshot s = snap;
  s.particles[3].velocity.y = std::nan("");
  auto what = find_blow_up(s, scene);
  REQUIRE(what);
  CHECK_THAT(*what, Catch::StartsWith("particle " + std::to_string(s.particles[3].id) + " at (") &&
                        Catch::Contains("non-finite velocity"));

  s = snap;
  s.particles[5].velocity = {0.0, 2.0 * speed_limit(scene), 0.0};
  what = find_blow_up(s, scene);
  REQUIRE(what);
  CHECK_THAT(*what, Catch::Contains("particle " + std::to_string(s.particles[5].id)) && Catch::Contains("has speed") &&
                        Catch::Contains("over the scene's limit"));

  s = snap;
  s.density[7] = 4.9 * scene.fluid.rest_density;  // inside the range
  CHECK_FALSE(find_blow_up(s, scene).has_value());
  s.density[7] = 5.5 * scene.fluid.rest_density;  // compressed past kMaxDensityRatio
  what = find_blow_up(s, scene);
  REQUIRE(what);
  CHECK_THAT(*what, Catch::Contains("particle " + std::to_string(s.particles[7].id)) &&
                        Catch::Contains("density ratio rho/rho0 = 5.5") && Catch::Contains(", 5]"));
  s.density[7] = 0.0;  // below half of a lone particle's own share
  what = find_blow_up(s, scene);
  REQUIRE(what);
  CHECK_THAT(*what, Catch::Contains("density ratio rho/rho0 = 0,"));
  // A lone particle's own share is inside the range: a splash is not a blow-up.
  s.density[7] = 2.0 * min_density_ratio(scene) * scene.fluid.rest_density;
  CHECK_FALSE(find_blow_up(s, scene).has_value());
}

TEST_CASE("DFSPH on Vulkan: a run stopped between outputs and resumed writes the uninterrupted run's bytes",
          "[runner][vulkan][dfsph]") {
  // The checkpoint holds the solves' warm starts (dfsph_warm, by particle id) and the last dt:
  // the resumed solves start where the uninterrupted run's did, on the device's floats.
  Scene scene = small_dam_break_dfsph();
  scene.time.duration = 0.03;
  scene.output.every = 0.01;
  scene.output.particles = true;
  const auto particles = seed_particles(scene);
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(particles.size()));
  const auto dir = std::filesystem::temp_directory_path() / "fluid_runner_dfsph_resume";
  std::filesystem::remove_all(dir);
  const auto run = [&](const std::string& name, std::optional<std::uint64_t> steps, bool resume) {
    auto b = make_backend("vulkan", plan, {true, -1});
    if (!resume) b->set_state(initial_state(particles));
    RunConfig config;
    config.out_dir = (dir / name).string();
    config.steps = steps;
    config.resume = resume;
    return run_simulation(*b, config);
  };
  const RunSummary whole = run("whole", std::nullopt, false);
  REQUIRE(whole.steps > 20);
  run("part", whole.steps / 2 + 1, false);
  const RunSummary rest = run("part", std::nullopt, true);
  CHECK(rest.steps == whole.steps);
  const auto files = [](const std::filesystem::path& d) {
    std::map<std::string, std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(d)) {
      const std::string name = e.path().filename().string();
      if (name == "summary.json" || name == "checkpoint.bin") continue;
      std::ifstream in(e.path(), std::ios::binary);
      out[name] = std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    return out;
  };
  const auto a = files(dir / "whole"), b = files(dir / "part");
  CHECK(a.size() == b.size());
  CHECK(a.count("particles_00003.ply") == 1);
  for (const auto& [name, bytes] : a) {
    INFO(name);
    REQUIRE(b.count(name) == 1);
    CHECK(b.at(name) == bytes);
  }
  std::filesystem::remove_all(dir);
}
