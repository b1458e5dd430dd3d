// Whole runs through the runner that fluidsim uses: step counts, output times, blow-up stops.
#include "backends.h"
#include "fluid/outputs.h"
#include "runner.h"
#include "test_util.h"

#include <filesystem>
#include <fstream>
#include <map>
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
  REQUIRE_THROWS_WITH(run_simulation(cpu, config), Catch::Contains("blew up at step") && Catch::Contains("limit"));
  CHECK(csv_rows(dir + "/stats.csv") >= 2);  // t = 0 and the failing step
  CHECK_FALSE(std::filesystem::exists(dir + "/summary.json"));
}
