// Direct3D 11 against the double-precision CPU reference, as test_vulkan.cpp does for Vulkan:
// every pass of the step on the same real mid-run states (with and without a terrain), a dam
// break run on both, the surface mesh vertex for vertex and the geometry-shader route triangle
// for triangle, and the device and shader errors. Runs on the WARP device (present on every
// Windows) unless FLUID_D3D11_DEVICE=hardware.
#include "fluid/collision.h"
#include "fluid/compare.h"
#include "fluid/d3d11_backend.h"
#include "dxbc_util.h"
#include "fluid/dxbc.h"
#include "fluid/policy.h"
#include "fluid/surface.h"
#include "fluid/terrain.h"
#include "mesh_util.h"
#include "pass_check.h"
#include "surface_check.h"
#include "temp_dir.h"
#include "test_util.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <unordered_map>

using namespace fluid;
using namespace fluid::test;

namespace {

std::unique_ptr<D3D11Backend> make_d3d11(const Plan& plan, D3D11Options o = {}) {
  const char* device = std::getenv("FLUID_D3D11_DEVICE");
  o.warp = !(device && std::string(device) == "hardware");
  return std::make_unique<D3D11Backend>(plan, o);
}

// ---- every pass once ----------------------------------------------------------------------------

// Every pass of the step once on the CPU and on D3D11 from the same state (the CPU's output of
// the pass before); the differences as a table (shown with -s), as test_vulkan.cpp's.
void compare_every_pass(const std::string& title, const Scene& scene, const Plan& plan, State input) {
  CpuBackend cpu(plan);
  auto dx = make_d3d11(plan);
  std::vector<Figure> figures;
  for (std::size_t i = 0; i < plan.passes.size(); ++i) {
    cpu.set_state(input);
    dx->set_state(input);
    cpu.run_passes(i, i + 1);
    dx->run_passes(i, i + 1);
    const State ref = cpu.get_state();
    INFO("d3d11");
    check_pass(scene, plan, plan.passes[i], input, ref, dx->get_state(), "cpu", &figures);
    input = ref;
  }
  // Every pass ran once, each timed (unless its interval was disjoint).
  for (std::size_t i = 0; i < plan.passes.size(); ++i) CHECK(dx->pass_timings()[i].runs <= 1);
  report_figures("d3d11: " + title, figures);
}

}  // namespace

TEST_CASE("every pass on D3D11 matches the CPU reference on a mid-run state", "[d3d11][passes]") {
  for (const PressureForce force : {PressureForce::Conservative, PressureForce::Paper}) {
    DYNAMIC_SECTION(pressure_force_name(force)) {
      Scene scene = small_dam_break();
      scene.fluid.pressure_force = force;
      // 300 steps of real physics (a collapsing column with a surge along the floor), as test_vulkan.cpp.
      const State input = cpu_state_after(scene, 300);
      compare_every_pass(std::string("small dam break after 300 steps, every pass once, ") + pressure_force_name(force),
                         scene, build_plan(scene, static_cast<std::uint32_t>(input.particles.size())), input);
    }
  }
}

TEST_CASE("every pass on D3D11 matches the CPU reference over rough terrain", "[d3d11][passes]") {
  // The height and normal maps are textures read through a point sampler, blended in the
  // shaders' arithmetic as the CPU blends its arrays (terrain.hlsli).
  for (const PressureForce force : {PressureForce::Conservative, PressureForce::Paper}) {
    DYNAMIC_SECTION(pressure_force_name(force)) {
      const TerrainSplash t = rough_ground_splash(force);
      compare_every_pass(std::string("rough ground after 240 steps, every pass once, ") + pressure_force_name(force),
                         t.scene, t.plan, t.state);
    }
  }
}

TEST_CASE("every pass on D3D11 matches the CPU reference without viscosity", "[d3d11][passes]") {
  // The forces variant without the viscosity term (mu = 0).
  Scene scene = small_dam_break();
  scene.fluid.viscosity = 0.0;
  const State input = cpu_state_after(scene, 100);
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(input.particles.size()));
  REQUIRE(plan.passes[plan.pass_index("forces")].shader == ShaderId::ForcesInviscid);
  compare_every_pass("small dam break without viscosity after 100 steps", scene, plan, input);
}

TEST_CASE("DFSPH: every pass on D3D11 matches the CPU reference, the solves' loops included",
          "[d3d11][passes][dfsph]") {
  // As test_vulkan.cpp's: 40 DFSPH steps in, every pass once (the indirect dispatches of the
  // solves' loops from the reference's solve state).
  const Scene scene = small_dam_break_dfsph();
  const State input = cpu_state_after(scene, 40);
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(input.particles.size()));
  REQUIRE(plan.loops.size() == 2);
  compare_every_pass("DFSPH small dam break after 40 steps, every pass once", scene, plan, input);
}

TEST_CASE("DFSPH: 60 steps on D3D11 follow the CPU reference's", "[d3d11][run][dfsph]") {
  const Scene scene = small_dam_break_dfsph();
  const auto seeded = seed_particles(scene);
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(seeded.size()));
  CpuBackend cpu(plan);
  auto dx = make_d3d11(plan);
  cpu.set_state(initial_state(seeded));
  dx->set_state(initial_state(seeded));
  for (int step = 1; step <= 60; ++step) {
    const StepScalars a = cpu.step(), b = dx->step();
    REQUIRE(b.dt == Approx(a.dt).epsilon(0.02));
    CHECK(b.iterations_density >= scene.fluid.min_iterations);
  }
  const ParticleSummary a = summarise_particles(cpu.snapshot().particles, scene.particle_mass());
  const ParticleSummary b = summarise_particles(dx->snapshot().particles, scene.particle_mass());
  REQUIRE(a.kinetic > 0.0);
  CHECK(std::abs(a.kinetic - b.kinetic) <= 0.01 * a.kinetic);
  CHECK(glm::length(a.com - b.com) <= 1e-3);
}

TEST_CASE("the terrain's textures on D3D11 are sampled as the reference samples its maps, on tiny maps",
          "[d3d11][terrain]") {
  for (const glm::uvec2 size : tiny_map_sizes()) {
    SECTION(std::to_string(size.x) + " x " + std::to_string(size.y) + " texels") {
      const TinyMapRun run = tiny_map_run(size);
      auto dx = make_d3d11(run.plan);
      check_tiny_map(*dx, run);
    }
  }
}

// ---- a run --------------------------------------------------------------------------------------

TEST_CASE("a 500-step dam break agrees between D3D11 and the CPU reference", "[d3d11][run]") {
  const Scene scene = small_dam_break();
  const auto seeded = seed_particles(scene);
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(seeded.size()));
  CpuBackend cpu(plan);
  auto dx = make_d3d11(plan);
  cpu.set_state(initial_state(seeded));
  dx->set_state(initial_state(seeded));
  for (int step = 1; step <= 500; ++step) {
    cpu.step();
    const StepScalars s = dx->step();
    REQUIRE(s.dt == Approx(*scene.time.dt).epsilon(1e-6));
    if (step % 100 != 0) continue;
    const ParticleSummary a = summarise_particles(cpu.snapshot().particles, scene.particle_mass());
    const ParticleSummary b = summarise_particles(dx->snapshot().particles, scene.particle_mass());
    INFO("step " << step << ": kinetic energy " << a.kinetic << " (cpu) vs " << b.kinetic << " (d3d11); "
                 << "centre of mass distance " << glm::length(a.com - b.com) << " m");
    // test_vulkan.cpp's bounds: kinetic energy within 1%, the centre of mass within 1e-4 m, the
    // bounding box within h / 4.
    REQUIRE(a.kinetic > 0.0);
    CHECK(std::abs(a.kinetic - b.kinetic) <= 0.01 * a.kinetic);
    CHECK(glm::length(a.com - b.com) <= 1e-4);
    for (int ax = 0; ax < 3; ++ax) {
      CHECK(std::abs(a.lo[ax] - b.lo[ax]) <= 0.25 * scene.h());
      CHECK(std::abs(a.hi[ax] - b.hi[ax]) <= 0.25 * scene.h());
    }
  }
  const auto timings = dx->pass_timings();
  REQUIRE(timings.size() == plan.passes.size());
  CHECK(timings[plan.pass_index("density")].runs > 0);  // not every frame can be disjoint
}

TEST_CASE("D3D11 emits particles into its capacity and refuses more", "[d3d11][run]") {
  const Scene scene = small_dam_break();
  auto ps = seed_particles(scene);
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(ps.size()));
  auto dx = make_d3d11(plan);
  // Several rounds on one device: live particles, then the rest emitted in two batches.
  const std::size_t n = ps.size();
  for (const std::size_t live : {std::size_t{100}, std::size_t{1}, n / 2, n - 1}) {
    INFO(live << " live, " << n - live << " emitted");
    dx->set_state(initial_state(std::vector<Particle>(ps.begin(), ps.begin() + static_cast<std::ptrdiff_t>(live))));
    const std::size_t mid = live + (n - live) / 2;
    dx->emit(std::vector<Particle>(ps.begin() + static_cast<std::ptrdiff_t>(live),
                                   ps.begin() + static_cast<std::ptrdiff_t>(mid)));
    dx->emit(std::vector<Particle>(ps.begin() + static_cast<std::ptrdiff_t>(mid), ps.end()));
    const Snapshot snap = dx->snapshot();
    REQUIRE(snap.particles.size() == n);
    CHECK(snap.step.n_active == n);
    // Every particle where it was put, the emitted ones after the live (in float, as uploaded).
    std::size_t misplaced = 0, first = n;
    for (std::size_t i = 0; i < n; ++i)
      if (snap.particles[i].position != glm::dvec3(glm::vec3(ps[i].position)) ||
          snap.particles[i].velocity != glm::dvec3(glm::vec3(ps[i].velocity)))
        first = std::min(first, i), ++misplaced;
    INFO("first misplaced: " << first);
    CHECK(misplaced == 0);
  }
  CHECK_THROWS_AS(dx->emit({ps[0]}), std::length_error);
}

// ---- the surface --------------------------------------------------------------------------------

namespace {

// The D3D11 mesh of the live particles of `state` against the reference (surface_check.h).
SurfaceMesh check_against_reference(const Scene& scene, const State& state, const Plan* plan_in = nullptr) {
  const Plan plan = plan_in ? *plan_in : surface_plan(scene, static_cast<std::uint32_t>(state.particles.size()));
  auto dx = make_d3d11(plan);
  dx->set_state(state);
  return check_surface_against_reference(*dx, scene, plan, state);
}

}  // namespace

TEST_CASE("D3D11 surface of a seeded block matches the reference mesh", "[d3d11][surface]") {
  const Scene scene = small_dam_break();
  const SurfaceMesh m = check_against_reference(scene, initial_state(seed_particles(scene)));
  REQUIRE(m.triangles.size() > 1000);
  CHECK(mesh_stats(m).closed());
}

TEST_CASE("D3D11 surface of a simulated dam break matches the reference", "[d3d11][surface]") {
  // Round and anisotropic kernels (surface.anisotropic).
  Scene scene = small_dam_break();
  scene.surface.anisotropic = GENERATE(false, true);
  const SurfaceMesh m = check_against_reference(scene, cpu_state_after(scene, 400));
  CHECK(m.triangles.size() > 1000);
}

TEST_CASE("D3D11 surface: no live particle gives an empty mesh", "[d3d11][surface]") {
  const Scene scene = small_dam_break();
  State s = initial_state(seed_particles(scene));
  s.step.n_active = 0;
  const SurfaceMesh m = check_against_reference(scene, s);
  CHECK(m.triangles.empty());
}

TEST_CASE("D3D11 surface grows its mesh buffers when the mesh does not fit", "[d3d11][surface]") {
  const Scene scene = small_dam_break();
  const auto ps = seed_particles(scene);
  Plan plan = surface_plan(scene, static_cast<std::uint32_t>(ps.size()));
  plan.params.surface.vertex_capacity = 16;
  plan.params.surface.triangle_capacity = 16;
  for (BufferDesc& b : plan.buffers) {
    if (b.id == ResourceId::Vertices) b.count = 16;
    if (b.id == ResourceId::Indices) b.count = 48;
  }
  CHECK(check_against_reference(scene, initial_state(ps), &plan).triangles.size() > 1000);
}

TEST_CASE("the D3D11 geometry-shader surface is the compute surface, triangle for triangle", "[d3d11][surface]") {
  Scene scene = small_dam_break();
  scene.surface.anisotropic = GENERATE(false, true);
  const State state = cpu_state_after(scene, 400);
  auto dx = make_d3d11(surface_plan(scene, static_cast<std::uint32_t>(state.particles.size())));
  dx->set_state(state);
  const SurfaceMesh welded = dx->extract_surface();
  // Asked for through the Backend interface, as fluidbench does.
  Backend& b = *dx;
  REQUIRE(b.has_geometry_shader_route());
  check_soup_matches(b.surface_geometry_shader(), welded);
  // Again after a change of state (the stream-output buffer is reused, and grown when too small).
  dx->set_state(initial_state(seed_particles(scene)));
  CHECK(dx->surface_geometry_shader().triangles.size() == dx->extract_surface().triangles.size());
  CHECK(dx->pass_timings().back().name == "surface_geometry");
}

TEST_CASE("D3D11 without surface passes says so", "[d3d11][surface]") {
  Scene scene = small_dam_break();
  scene.output.surface = false;
  auto dx = make_d3d11(build_plan(scene, static_cast<std::uint32_t>(seed_particles(scene).size())));
  CHECK_THROWS_WITH(dx->extract_surface(), Catch::Contains("no surface passes"));
  CHECK_THROWS_WITH(dx->surface_geometry_shader(), Catch::Contains("no surface passes"));
}

// ---- errors -------------------------------------------------------------------------------------

TEST_CASE("a D3D11 creation that runs out of memory names the buffer and its size", "[d3d11][errors][faults]") {
  // Injected through D3D11Options::memory_budget, which fails a creation past it as the device's
  // own E_OUTOFMEMORY would: at the first buffer and part of the way through (the backend's
  // resources are COM references, released by their owners on the throw).
  const Scene scene = small_dam_break();
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(seed_particles(scene).size()));
  const std::uint64_t need = plan.device_bytes();
  std::set<std::string> failed_at;
  for (const std::uint64_t budget : {std::uint64_t{0}, need / 3, need * 2 / 3}) {
    D3D11Options o;
    o.memory_budget = budget;
    try {
      auto b = make_d3d11(plan, o);
      FAIL("a budget of " << budget << " B held the " << need << " B of the plan");
    } catch (const D3D11Error& e) {
      const std::string m = e.what();
      INFO(m);
      CHECK(e.unavailable());
      CHECK_THAT(m, Catch::Contains("scene too large for the device") && Catch::Contains("E_OUTOFMEMORY") &&
                        Catch::Contains("of the memory budget's " + std::to_string(budget)));
      const auto at = m.find(" bytes for "), end = m.find("' failed");
      REQUIRE(at != std::string::npos);
      REQUIRE(end != std::string::npos);
      failed_at.insert(m.substr(at + 11, end + 1 - at - 11));
    }
  }
  for (const auto& f : failed_at) UNSCOPED_INFO("failed at " << f);
  CHECK(failed_at.size() >= 2);  // different places
  D3D11Options o;
  o.memory_budget = 2 * need + (16u << 20);
  auto b = make_d3d11(plan, o);
  b->set_state(initial_state(seed_particles(scene)));
  CHECK(std::isfinite(b->step().dt));
}

TEST_CASE("D3D11 device and shader errors are clear", "[d3d11][errors]") {
  const Scene scene = small_dam_break();
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(seed_particles(scene).size()));
  SECTION("an adapter index beyond the machine's") {
    D3D11Options o;
    o.adapter_index = 99;
    try {
      D3D11Backend b(plan, o);
      FAIL("made a device on adapter 99");
    } catch (const NoD3D11DeviceError& e) {
      CHECK_THAT(e.what(), Catch::Contains("no DXGI adapter 99"));
    }
  }
  SECTION("WARP and an adapter index together") {
    D3D11Options o;
    o.warp = true;
    o.adapter_index = 0;
    CHECK_THROWS_AS(D3D11Backend(plan, o), std::invalid_argument);
  }
  // Shaders are compiled at build time (a broken one stops the build: scripts/cross_build_windows.sh
  // checks that); what the device is given is checked where it is loaded.
  SECTION("bytes that are not DXBC are named with the shader they replace") {
    D3D11Options o;
    o.shaders = {{"grid_clear", {'n', 'o', 't', ' ', 'D', 'X', 'B', 'C'}}};
    CHECK_THROWS_WITH(make_d3d11(plan, o), Catch::Contains("grid_clear") && Catch::Contains("not a readable DXBC"));
  }
  SECTION("a shader of another stage is refused") {
    D3D11Options o;
    const std::vector<EmbeddedDxbc> all = hlsl_dxbc();
    const auto vs = std::find_if(all.begin(), all.end(), [](const EmbeddedDxbc& e) { return e.profile == "vs_5_0"; });
    REQUIRE(vs != all.end());
    o.shaders = {{"grid_clear", std::vector<unsigned char>(vs->code.begin(), vs->code.end())}};
    CHECK_THROWS_WITH(make_d3d11(plan, o), Catch::Contains("grid_clear") && Catch::Contains("numthreads(0, 0, 0)"));
  }
  SECTION("a shader whose registers disagree with its pass") {
    D3D11Options o;
    // grid_clear binds cell_count (u0) and step (u1) read-write; an SRV t5 is not bound.
    o.shaders = {{"grid_clear", stand_in("wrong_register.hlsl")}};
    CHECK_THROWS_WITH(make_d3d11(plan, o), Catch::Contains("grid_clear") && Catch::Contains("'c' at t5") &&
                                               Catch::Contains("u0 cell_count, u1 step"));
  }
  SECTION("a shader whose element size disagrees with the buffer") {
    D3D11Options o;
    o.shaders = {{"grid_clear", stand_in("wrong_stride.hlsl")}};
    CHECK_THROWS_WITH(make_d3d11(plan, o), Catch::Contains("stride of 4 bytes") && Catch::Contains("48 bytes"));
  }
  SECTION("a group size other than the pass's") {
    D3D11Options o;
    o.shaders = {{"grid_clear", stand_in("wrong_group.hlsl")}};
    CHECK_THROWS_WITH(make_d3d11(plan, o), Catch::Contains("numthreads(64, 1, 1)"));
  }
  SECTION("a shader folder without the file keeps the build's shader; with it, its file is used") {
    TempDir dir;
    D3D11Options o;
    o.shader_dir = dir.path.string();
    CHECK_NOTHROW(make_d3d11(plan, o));  // an empty folder: the build's shaders
    const std::vector<unsigned char> blob = stand_in("wrong_group.hlsl");
    std::ofstream(dir.file("grid_clear.dxbc"), std::ios::binary)
        .write(reinterpret_cast<const char*>(blob.data()), static_cast<std::streamsize>(blob.size()));
    // The file replaces grid_clear, and the message says where the DXBC came from.
    CHECK_THROWS_WITH(make_d3d11(plan, o),
                      Catch::Contains("numthreads(64, 1, 1)") && Catch::Contains(dir.file("grid_clear.dxbc")));
  }
}

TEST_CASE("every shader of a terrain plan with a surface loads at feature level 11_0", "[d3d11]") {
  // The plan numbers each pass's UAVs from u0 (assign_registers; test_cpu.cpp checks the
  // numbers); the shaders were compiled with the same, and the device holds every one it loads
  // against its pass (above: a disagreement is refused).
  Scene scene = rough_ground_scene();
  scene.output.surface = true;
  auto dx = make_d3d11(build_plan(scene, 64));
  CHECK_THAT(dx->device_name(), Catch::Contains("feature level 11_0"));
}

TEST_CASE("every shader of the plan is embedded as DXBC", "[d3d11]") {
  std::map<std::string, EmbeddedDxbc> stems;
  for (const EmbeddedDxbc& e : hlsl_dxbc()) CHECK(stems.emplace(std::string(e.stem), e).second);  // once each
  for (std::size_t i = 0; i < kShaderIdCount; ++i) {
    // The drawn geometry route (its fragment stage) is the Vulkan backend's only.
    if (static_cast<ShaderId>(i) == ShaderId::SurfaceShade) continue;
    const std::string stem = shader_stem(static_cast<ShaderId>(i));
    INFO(stem);
    const auto it = stems.find(stem);
    REQUIRE(it != stems.end());
    const EmbeddedDxbc& e = it->second;
    // The profile follows the file: <stem>.vs.hlsl, <stem>.gs.hlsl, else compute.
    const std::string file(e.file);
    CHECK(e.profile == (file.ends_with(".vs.hlsl") ? "vs_5_0" : file.ends_with(".gs.hlsl") ? "gs_5_0" : "cs_5_0"));
    // A DXBC container: the magic, then (after the 16-byte checksum and the version) its size.
    REQUIRE(e.code.size() > 32);
    CHECK(std::string(reinterpret_cast<const char*>(e.code.data()), 4) == "DXBC");
    std::uint32_t size = 0;
    std::memcpy(&size, e.code.data() + 24, 4);
    CHECK(size == e.code.size());
  }
  // The variants are one source compiled with defines (shaders_hlsl/Shaders.cmake).
  CHECK(stems.at("forces_inviscid").file == "forces.hlsl");
  CHECK(stems.at("forces_tension_inviscid").file == "forces.hlsl");
  CHECK(stems.at("forces_tension_inviscid").code.size() != stems.at("forces").code.size());
}
