// fluid::Simulation (simulation/include/fluid/simulation.h): the same terrain on every backend,
// its errors for bad input, and stepping as the runner steps. Vulkan with the validation layer on.
#include "fluid/policy.h"
#include "fluid/simulation.h"
#if FLUID_HAVE_VULKAN
#include "fluid/vulkan_backend.h"
#endif

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <string>

using namespace fluid;
using Catch::Matchers::Contains;

namespace {

SimulationOptions on(const std::string& backend) {
  SimulationOptions o;
  o.backend = backend;
  o.backend_options.validation = true;
  o.surface = false;
  return o;
}

// A small dam break: 4 x 8 x 4 particles.
Scene small_scene() {
  Scene sc = load_scene(FLUID_SOURCE_DIR "/scenes/dam_break.json");
  sc.domain = {{0.0, 0.0, 0.0}, {0.4, 0.3, 0.1}};
  sc.fluid.spacing = 0.02;
  sc.blocks = {{{0.0, 0.0, 0.0}, {0.08, 0.16, 0.08}}};
  sc.output.particles = sc.output.surface = false;
  validate_scene(sc);
  return sc;
}

}  // namespace

#if FLUID_HAVE_VULKAN
TEST_CASE("Simulation gives a mesh terrain with render gpu the same height map on cpu and vulkan",
          "[simulation][vulkan]") {
  const Scene scene = load_scene(FLUID_SOURCE_DIR "/scenes/waterfall.json");
  REQUIRE(scene.terrain.source == TerrainSource::Mesh);
  REQUIRE(scene.terrain.gpu_render);
  const Simulation cpu(scene, on("cpu"));
  Simulation vk(scene, on("vulkan"));
  const HeightField &a = cpu.terrain(), &b = vk.terrain();
  REQUIRE(!a.empty());
  REQUIRE(a.nx == b.nx);
  REQUIRE(a.nz == b.nz);
  REQUIRE(a.height.size() == b.height.size());
  REQUIRE(a.normal.size() == b.normal.size());
  // Bit for bit: one map, rendered once by the Vulkan height renderer for each.
  CHECK(std::memcmp(a.height.data(), b.height.data(), a.height.size() * sizeof(float)) == 0);
  CHECK(std::memcmp(a.normal.data(), b.normal.data(), a.normal.size() * sizeof(glm::vec3)) == 0);
  // ... and the Vulkan renderer's, not the CPU rasteriser's (they differ at triangle edges).
  const HeightField raster = terrain_for(scene, "cpu");
  CHECK(std::memcmp(a.height.data(), raster.height.data(), a.height.size() * sizeof(float)) != 0);
  auto* backend = dynamic_cast<VulkanBackend*>(&vk.backend());
  REQUIRE(backend != nullptr);
  CHECK(backend->validation_messages().empty());
}
#endif

TEST_CASE("Simulation names the allowed backends for an unknown one", "[simulation]") {
  SimulationOptions o;
  o.backend = "d3d12";
  try {
    const Simulation sim(small_scene(), o);
    FAIL("no error for backend 'd3d12'");
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    CHECK_THAT(what, Contains("unknown backend 'd3d12' (allowed: cpu"));
    for (const std::string& name : backend_names()) CHECK_THAT(what, Contains(name));
  }
}

TEST_CASE("Simulation rejects a scene without particles", "[simulation]") {
  Scene sc = small_scene();
  sc.blocks.clear();
  REQUIRE_THROWS_AS(Simulation(sc), SceneError);
  REQUIRE_THROWS_WITH(Simulation(sc), Contains("scene has no particles"));
}

TEST_CASE("Simulation checks a scene built in C++ as the JSON loader does", "[simulation]") {
  // Filled in from C++ with the defaults: the name is "scene", which validate_scene accepts.
  Scene sc;
  sc.domain = {{0.0, 0.0, 0.0}, {0.2, 0.2, 0.2}};
  sc.blocks = {{{0.0, 0.0, 0.0}, {0.08, 0.08, 0.08}}};
  CHECK(sc.name == "scene");
  CHECK_NOTHROW(validate_scene(sc));
  CHECK(Simulation(sc).seeded().size() == 64);
  // A negative spacing and an inverted domain: refused naming the field, not a bad_alloc or a run.
  Scene bad = sc;
  bad.fluid.spacing = -0.02;
  REQUIRE_THROWS_AS(Simulation(bad), SceneError);
  REQUIRE_THROWS_WITH(Simulation(bad), Contains("fluid.spacing"));
  bad = sc;
  bad.domain.max.y = -1.0;
  REQUIRE_THROWS_AS(Simulation(bad), SceneError);
  REQUIRE_THROWS_WITH(Simulation(bad), Contains("domain"));
  bad = sc;
  bad.name = "a/b";
  REQUIRE_THROWS_WITH(Simulation(bad), Contains("name"));
}

TEST_CASE("a CPU scene larger than the host memory is refused before anything is allocated, naming the need",
          "[simulation]") {
  const Scene sc = load_scene(FLUID_SOURCE_DIR "/scenes/bench/dam_break_64k.json");
  SimulationOptions so;
  so.host_memory = 32ull << 20;  // 32 MiB: the 64,000 particles need about 131 MiB
  try {
    Simulation sim(sc, so);
    FAIL("a 64,000-particle CPU scene was made within 32 MiB");
  } catch (const HostMemoryError& e) {
    CHECK(e.unavailable());
    CHECK_THAT(e.what(), Contains("scene too large for this machine's memory") && Contains("64000 particles") &&
                             Contains("0.03 GiB are allowed (SimulationOptions::host_memory)") &&
                             Contains("raise fluid.spacing"));
  }
  CHECK(cpu_reference_bytes(64000) > (100ull << 20));
  CHECK(cpu_reference_bytes(64000) < (200ull << 20));  // 74 MB resident, measured (simulation.h)
  so.host_memory = 1ull << 30;
  CHECK_NOTHROW(Simulation(sc, so));
  // The machine's own figure where it can be read (Linux: MemAvailable).
#if defined(__linux__)
  REQUIRE(available_host_memory().has_value());
  CHECK(*available_host_memory() > (16ull << 20));
#endif
}

TEST_CASE("a scene built in C++ gets the documented defaults, and a liquid inside the terrain is refused by name",
          "[simulation][terrain]") {
  Scene sc;
  sc.domain = {{0.0, 0.0, 0.0}, {0.4, 0.3, 0.4}};
  // A terrain without extents spans the domain, as the JSON loader's does: a 0.1 m step at x = 0.2.
  sc.terrain.source = TerrainSource::Shapes;
  sc.terrain.resolution = {16, 16};
  TerrainShape step;
  step.type = ShapeType::Step;
  step.point = {0.2, 0.0};
  step.height = 0.1;
  sc.terrain.shapes = {step};
  sc.blocks = {{{0.0, 0.0, 0.0}, {0.16, 0.08, 0.16}}};  // on the low side
  CHECK_NOTHROW(validate_scene(sc));
  Simulation ok(sc);
  CHECK(ok.plan().terrain.min == glm::dvec2(0.0, 0.0));
  CHECK(ok.plan().terrain.max == glm::dvec2(0.4, 0.4));
  // An emitter without a stop emits until time.duration, as one in JSON without "stop" does.
  Emitter e;
  e.position = {0.1, 0.25, 0.1};
  e.radius = 0.02;
  e.rate = 100.0;
  sc.emitters = {e};
  sc.time.duration = 2.0;
  CHECK(std::isinf(e.stop));
  CHECK(sc.capacity() == 8 * 4 * 8 + 200);  // the block's, and 100 a second for 2 s
  CHECK_NOTHROW(Simulation(sc));
  // A block that reaches the raised side: named, with the ground's height and the min.y that clears it.
  Scene bad = sc;
  bad.blocks = {{{0.0, 0.0, 0.0}, {0.08, 0.08, 0.08}}, {{0.24, 0.02, 0.0}, {0.32, 0.1, 0.08}}};
  REQUIRE_THROWS_AS(Simulation(bad), SceneError);
  REQUIRE_THROWS_WITH(Simulation(bad), Contains("blocks[1] lies partly inside the terrain") &&
                                           Contains("the ground is at y = 0.1") && Contains("blocks[1].min.y"));
  bad = sc;
  bad.emitters[0].position = {0.3, 0.05, 0.1};
  REQUIRE_THROWS_WITH(Simulation(bad), Contains("emitters[0].position") && Contains("inside the terrain"));
}

TEST_CASE("Simulation rejects a capacity below the seeded particles", "[simulation]") {
  SimulationOptions o;
  o.capacity = 10;
  REQUIRE_THROWS_AS(Simulation(small_scene(), o), std::invalid_argument);
  REQUIRE_THROWS_WITH(Simulation(small_scene(), o), Contains("capacity 10 is below the scene's 128 seeded"));
}

TEST_CASE("advance can end on an exact time, on each backend and solver, and the cap is lifted after", "[simulation]") {
  std::vector<std::string> backends = {"cpu"};
#if FLUID_HAVE_VULKAN
  backends.push_back("vulkan");
#endif
  for (const Solver solver : {Solver::Wcsph, Solver::Dfsph})
    for (const std::string& b : backends) {
      INFO(b << ", " << solver_name(solver));
      Scene sc = small_scene();  // adaptive steps (time.cfl)
      sc.fluid.solver = solver;
      if (solver == Solver::Dfsph) sc.fluid.artificial_viscosity = 0.0, sc.time.cfl = 0.5;
      SimulationOptions so;
      so.backend = b;
      Simulation loose(sc, so), exact(sc, so);
      loose.advance(0.02);
      CHECK(loose.time() > 0.02);  // past it by part of a step
      const std::uint64_t n = exact.advance(0.02, true);
      CHECK(n >= 1);
      if (b == "cpu") CHECK(exact.time() == Approx(0.02).margin(1e-12));
      else CHECK(exact.time() == Approx(0.02).margin(5e-9));
      // And again from there, then the steps are the bound's again (not the last capped one's).
      exact.advance(0.0137, true);
      CHECK(exact.time() == Approx(0.0337).margin(1e-8));
      loose.advance(0.0137);
      const double after = exact.step().dt;
      const double loose_dt = loose.step().dt;
      CHECK(after == Approx(loose_dt).epsilon(0.5));  // the CFL bound of a similar state, not a sliver
    }
  // A fixed time.dt ends on its multiple, exact or not; the cap is checked.
  Scene fixed = small_scene();
  fixed.time.dt = 3e-4;
  Simulation f(fixed);
  CHECK(f.advance(0.001, true) == 4);
  CHECK(f.time() == Approx(0.0012));
  CHECK_THROWS_AS(f.backend().set_dt_cap(0.0), std::invalid_argument);
  CHECK_THROWS_AS(f.backend().set_dt_cap(1.0), std::invalid_argument);
}

TEST_CASE("Simulation steps as the runner does, and resets to the seeded state", "[simulation]") {
  Scene sc = small_scene();
  sc.time.dt = 2.5e-4;
  Simulation stepped(sc);
  CHECK(stepped.plan().n_particles == 128);
  CHECK(stepped.advance(10 * 2.5e-4) == 10);
  CHECK(stepped.steps() == 10);
  CHECK(stepped.time() == 10 * 2.5e-4);
  Simulation whole(sc);
  RunConfig config;
  config.steps = 10;
  const RunSummary s = whole.run(config);
  CHECK(s.steps == 10);
  CHECK(whole.time() == s.simulated_time);
  CHECK_THROWS_AS(whole.step(), std::logic_error);
  const Snapshot a = stepped.snapshot(), b = whole.snapshot();
  REQUIRE(a.particles.size() == b.particles.size());
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    CHECK(a.particles[i].position == b.particles[i].position);
    CHECK(a.particles[i].velocity == b.particles[i].velocity);
  }
  stepped.reset();
  CHECK(stepped.time() == 0.0);
  CHECK(stepped.steps() == 0);
  const auto seeded = seed_particles(sc);
  const Snapshot c = stepped.snapshot();
  REQUIRE(c.particles.size() == seeded.size());
  CHECK(c.particles[0].position == seeded[0].position);
}
