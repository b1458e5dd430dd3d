// Extreme cases of stability: stiffness at both ends of the stability map's range, all
// particles coincident or in one cell, a single free particle, zero and very large viscosity,
// and scenes at and over the device's capacity. Each runs on the CPU reference and on Vulkan
// (validation on). The high-speed drop onto spikes is in test_collision.cpp, with the blow-up
// check of the runner added there.
#include "backends.h"
#include "fluid/policy.h"
#include "fluid/terrain.h"
#include "fluid/vulkan_backend.h"
#include "fluid/vulkan_context.h"
#include "runner.h"
#include "test_util.h"
#include "vk_instance.h"
#include "vk_util.h"

#include <glm/geometric.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

using namespace fluid;
using namespace fluid::test;

namespace {

// A 0.3 m box with a 0.1 m cube of 125 particles resting on its floor.
Scene small_block(double stiffness, double viscosity) {
  Scene s;
  s.name = "extreme";
  s.domain = {{0.0, 0.0, 0.0}, {0.3, 0.3, 0.3}};
  s.fluid.spacing = 0.02;
  s.fluid.stiffness = stiffness;
  s.fluid.viscosity = viscosity;
  s.blocks = {{{0.1, 0.0, 0.1}, {0.2, 0.1, 0.2}}};
  s.time.duration = 1.0;
  s.output.every = 1.0;
  s.output.particles = false;
  validate_scene(s);
  return s;
}

std::unique_ptr<Backend> backend(const std::string& name, const Plan& plan) {
  return make_backend(name, plan, {true, -1});
}

void check_vulkan_clean(Backend& b) {
  if (auto* vk = dynamic_cast<VulkanBackend*>(&b)) require_no_validation_messages(*vk);
}

bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Every live particle finite and inside the domain (the wall pass keeps them there; float
// rounding on the device: 1e-5 m).
void require_finite_in_box(const Snapshot& snap, const Scene& scene) {
  for (const Particle& p : snap.particles) {
    INFO("particle " << p.id << " at (" << p.position.x << ", " << p.position.y << ", " << p.position.z << ")");
    REQUIRE(finite(p.position));
    REQUIRE(finite(p.velocity));
    for (int a = 0; a < 3; ++a) {
      REQUIRE(p.position[a] >= scene.domain.min[a] - 1e-5);
      REQUIRE(p.position[a] <= scene.domain.max[a] + 1e-5);
    }
  }
}

}  // namespace

TEST_CASE("stiffness at both ends of the map's range stays finite in the box at the bound", "[extreme][vulkan]") {
  for (const double k : {1.0, 1e7}) {
    Scene scene = small_block(k, 0.1);
    scene.time.dt = dt_bound(scene);  // k = 1: kDtMax (5 ms); k = 1e7: cfl h / c_s = 5.06e-6 s
    for (const std::string name : {"cpu", "vulkan"}) {
      DYNAMIC_SECTION(name << ", k = " << k) {
        const auto ps = seed_particles(scene);
        auto b = backend(name, build_plan(scene, static_cast<std::uint32_t>(ps.size())));
        b->set_state(initial_state(ps));
        for (int i = 0; i < 200; ++i) {  // k = 1: 1 s simulated; k = 1e7: 1 ms (some 10 sound crossings of h)
          const StepScalars s = b->step();
          REQUIRE(std::isfinite(s.max_speed));
          REQUIRE(std::isfinite(s.max_accel));
        }
        const Snapshot snap = b->snapshot();
        require_finite_in_box(snap, scene);
        if (k == 1e7) {
          // The stiff liquid stays at rest density: the runner's check finds nothing.
          const auto what = find_blow_up(snap, scene);
          INFO(what.value_or(""));
          CHECK_FALSE(what.has_value());
        }
        check_vulkan_clean(*b);
      }
    }
  }
}

TEST_CASE("the adaptive step shrinks as 1 / sqrt(k)", "[extreme][vulkan]") {
  Scene soft = small_block(1e3, 0.1), stiff = small_block(1e7, 0.1);
  soft.time.dt.reset(), stiff.time.dt.reset();
  const auto ps = seed_particles(stiff);
  REQUIRE(std::string(dt_bounds(stiff).term()).rfind("CFL", 0) == 0);
  for (const std::string name : {"cpu", "vulkan"}) {
    SECTION(name) {
      auto a = backend(name, build_plan(soft, static_cast<std::uint32_t>(ps.size())));
      auto b = backend(name, build_plan(stiff, static_cast<std::uint32_t>(ps.size())));
      a->set_state(initial_state(ps)), b->set_state(initial_state(ps));
      const double dt_soft = a->step().dt, dt_stiff = b->step().dt;
      // From rest (|v|max = 0 in the first step): the CFL bound cfl h / c_s exactly (float on the
      // device), and 100x smaller for 1e4 times the stiffness.
      CHECK(dt_stiff == Approx(dt_bound(stiff)).epsilon(1e-5));
      CHECK(dt_stiff == Approx(0.4 * 0.04 / std::sqrt(1e7)).epsilon(1e-5));
      CHECK(dt_soft / dt_stiff == Approx(100.0).epsilon(1e-4));
      // And it stays there while the stiff liquid rests (|v| << c_s = 3162 m/s; the density error
      // of the walls' share at the block's edges sets |v|max to about 4.5 m/s here, 0.14%).
      for (int i = 0; i < 20; ++i) CHECK(b->step().dt == Approx(dt_bound(stiff)).epsilon(3e-3));
      check_vulkan_clean(*a);
      check_vulkan_clean(*b);
    }
  }
}

TEST_CASE("coincident particles stay finite or stop with the blow-up message", "[extreme][vulkan]") {
  Scene scene = unit_box_scene();  // h = 0.1, cells of 0.1
  scene.time.dt.reset();
  scene.output.every = 0.01;
  scene.output.particles = false;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> in_cell(0.401, 0.499);
  struct Case {
    const char* what;
    std::vector<glm::dvec3> xs;
  };
  std::vector<Case> cases{{"64 at one point", std::vector<glm::dvec3>(64, glm::dvec3(0.45, 0.45, 0.45))},
                          {"400 in one cell", {}}};
  for (int i = 0; i < 400; ++i) cases[1].xs.push_back({in_cell(rng), in_cell(rng), in_cell(rng)});
  for (const Case& c : cases)
    for (const std::string name : {"cpu", "vulkan"}) {
      DYNAMIC_SECTION(c.what << " on " << name) {
        const auto ps = with_ids(c.xs);
        const Plan plan = build_plan(scene, static_cast<std::uint32_t>(ps.size()));
        // Stepped directly: no crash, nothing non-finite (coincident pairs have no direction:
        // the pressure force between them must be zero, not NaN).
        {
          auto b = backend(name, plan);
          b->set_state(initial_state(ps));
          for (int i = 0; i < 20; ++i) {
            const StepScalars s = b->step();
            REQUIRE(std::isfinite(s.dt));
            REQUIRE(s.dt > 0.0);
          }
          for (const Particle& p : b->snapshot().particles) REQUIRE(finite(p.position));
          check_vulkan_clean(*b);
        }
        // Through the runner: its density check stops it at once (rho / rho_0 far above 2),
        // naming a particle, or it completes with a finite state.
        auto b = backend(name, plan);
        b->set_state(initial_state(ps));
        RunConfig config;
        config.steps = 20;
        try {
          const RunSummary s = run_simulation(*b, config);
          CHECK(s.nan_count == 0);
        } catch (const std::runtime_error& e) {
          CHECK_THAT(e.what(), Catch::Contains("blew up at step") && Catch::Contains("particle"));
        }
        check_vulkan_clean(*b);
      }
    }
}

TEST_CASE("a single particle falls freely, then rests on the floor", "[extreme][vulkan]") {
  Scene scene;
  scene.name = "one_particle";
  scene.domain = {{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}};
  scene.fluid.spacing = 0.02;                              // h = 0.04
  scene.blocks = {{{0.5, 0.8, 0.5}, {0.52, 0.82, 0.52}}};  // one lattice point: (0.51, 0.81, 0.51)
  const double dt = 1e-3;
  scene.time.dt = dt;
  validate_scene(scene);
  auto ps = seed_particles(scene);
  REQUIRE(ps.size() == 1);
  const glm::dvec3 x0 = ps[0].position, v0{0.3, 0.0, -0.2}, g = scene.gravity;
  ps[0].velocity = v0;
  for (const std::string name : {"cpu", "vulkan"}) {
    SECTION(name) {
      auto b = backend(name, build_plan(scene, 1));
      b->set_state(initial_state(ps));
      double worst = 0.0;
      int free_steps = 0;
      for (int n = 1; n <= 3000; ++n) {
        b->step();
        if (n > 450) continue;  // past the floor by t = 0.40 s (0.77 m of fall to within h)
        const Particle p = b->snapshot().particles[0];
        REQUIRE(finite(p.position));
        const double t = n * dt;
        if (p.position.y > x0.y - 0.5 * 9.81 * 0.3 * 0.3 && p.position.y > scene.h()) {
          // Alone, its density m W(0) is far below rho_0: no pressure (clamped), no viscosity, no
          // wall share beyond h from the walls: a = g. Semi-implicit Euler puts it at
          // x0 + v0 t + g t^2 / 2 + g t dt / 2 (the O(dt) offset of the scheme, stated as the
          // tolerance) plus float rounding on the device (1e-5 m).
          const glm::dvec3 exact = x0 + v0 * t + 0.5 * g * t * t;
          const double err = glm::length(p.position - exact);
          worst = std::max(worst, err);
          INFO("step " << n << ": " << p.position.y << " against " << exact.y);
          REQUIRE(err <= 0.5 * glm::length(g) * t * dt + 1e-5);
          ++free_steps;
        }
      }
      CHECK(free_steps >= 295);  // about 0.3 s of free fall checked (0.44 m)
      // Then it lies on the floor: within h of it, no vertical motion left (c = 1 removes the
      // normal velocity; the tangential one stays, there is no friction).
      const Particle p = b->snapshot().particles[0];
      CHECK(p.position.y >= 0.0);
      CHECK(p.position.y <= scene.h());
      CHECK(std::abs(p.velocity.y) < 0.05);
      check_vulkan_clean(*b);
    }
  }
}

TEST_CASE("zero and very large viscosity", "[extreme][vulkan]") {
  for (const double mu : {0.0, 1e3}) {
    Scene scene = small_block(1e3, mu);
    scene.time.dt.reset();
    const DtBound bound = dt_bounds(scene);
    if (mu == 0.0) {
      CHECK(std::isinf(bound.viscous));
      CHECK(std::string(bound.term()).rfind("CFL", 0) == 0);
    } else {
      // kViscLambda h^2 rho_0 / mu with h = 0.04: 0.05 * 1.6e-3 * 1e3 / 1e3 = 8e-5 s, under the
      // CFL bound 5.06e-4 s: the viscous term sets the step.
      CHECK(bound.viscous == Approx(kViscLambda * 0.04 * 0.04 * 1000.0 / mu));
      CHECK(std::string(bound.term()).rfind("viscous", 0) == 0);
    }
    for (const std::string name : {"cpu", "vulkan"}) {
      DYNAMIC_SECTION(name << ", mu = " << mu) {
        const auto ps = seed_particles(scene);
        auto b = backend(name, build_plan(scene, static_cast<std::uint32_t>(ps.size())));
        b->set_state(initial_state(ps));
        RunConfig config;
        config.steps = 50;
        const RunSummary s = run_simulation(*b, config);  // throws on a blow-up
        CHECK(s.steps == 50);
        CHECK(s.nan_count == 0);
        // From rest the step is the bound's term: |v| stays far below c_s over 50 steps.
        // (mu = 0: the CFL bound's |v|max grows to ~0.15 m/s, 0.5% of c_s = 31.6 m/s.)
        CHECK(s.simulated_time == Approx(50 * bound.dt()).epsilon(mu == 0.0 ? 1e-2 : 1e-5));
        const Snapshot snap = b->snapshot();
        require_finite_in_box(snap, scene);
        // The block stays at rest: no mode of the explicit viscosity grows on the viscous bound
        // (the block's fall under gravity in these <= 25 ms is 0.25 m/s at most).
        double v_max = 0.0;
        for (const Particle& p : snap.particles) v_max = std::max(v_max, glm::length(p.velocity));
        CHECK(v_max < 0.5);
        check_vulkan_clean(*b);
      }
    }
  }
}

TEST_CASE("the device's largest particle count is accepted, one more is refused before allocation",
          "[extreme][vulkan][capacity]") {
  // The device's limits, as the backend reads them.
  vk::Instance inst = vk::create_instance("fluid_tests", false, nullptr);
  const vk::PickedDevice dev = vk::pick_device(inst.instance, -1, VK_QUEUE_COMPUTE_BIT, "compute");
  VkPhysicalDeviceMemoryProperties mem{};
  vkGetPhysicalDeviceMemoryProperties(dev.physical, &mem);
  inst.destroy();
  VkDeviceSize heap = 0;
  for (std::uint32_t i = 0; i < mem.memoryHeapCount; ++i)
    if (mem.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) heap = std::max(heap, mem.memoryHeaps[i].size);
  const std::uint64_t range = dev.props.limits.maxStorageBufferRange;

  // The plan's bytes grow linearly in n: the per-particle buffers plus the staging buffer (as
  // large as the largest buffer, the particles').
  const Scene scene = small_dam_break();
  const auto bytes = [&](std::uint32_t n) {
    const Plan p = build_plan(scene, n, PlanOptions{false});
    std::uint64_t largest = 0;
    for (const auto& b : p.buffers) largest = std::max(largest, b.bytes());
    return p.device_bytes() + largest;
  };
  // (At counts where a per-particle buffer is the largest: at a thousand particles the boundary
  // samples' can be.)
  const std::uint64_t per_particle = bytes(200000) - bytes(100000);
  REQUIRE(per_particle % 100000 == 0);
  const std::uint64_t fixed = bytes(100000) - per_particle;
  const std::uint64_t by_range = range / sizeof(gpu::Particle);
  const std::uint64_t by_heap = heap > fixed ? (heap - fixed) / (per_particle / 100000) : 0;
  const std::uint64_t by_groups = std::uint64_t{dev.props.limits.maxComputeWorkGroupCount[0]} * FLUID_GROUP_PARTICLES;
  const std::uint64_t n_max = std::min({by_range, by_heap, by_groups, std::uint64_t{SceneLimits::max_particles}});
  INFO("maxStorageBufferRange " << range << " B, device-local heap " << heap << " B: at most " << by_range
                                << " particles by the buffer range, " << by_heap << " by the heap, " << by_groups
                                << " by the work-group count; n_max " << n_max);
  REQUIRE(n_max < SceneLimits::max_particles);  // else the scene's own limit refuses it first
  REQUIRE(n_max > 65536);

  SECTION("one over the maximum: a DeviceCapacityError naming the buffer and the limit, before any allocation") {
    const auto n = static_cast<std::uint32_t>(n_max + 1);
    const Plan plan = build_plan(scene, n, PlanOptions{false});
    const auto t0 = std::chrono::steady_clock::now();
    try {
      validated_vulkan(plan);
      FAIL("a plan of " << n << " particles was accepted");
    } catch (const DeviceCapacityError& e) {
      const std::string m = e.what();
      INFO(m);
      if (n_max == by_range) {
        CHECK_THAT(m, Catch::Contains("buffer 'particles'") && Catch::Contains(std::to_string(range)));
      } else if (n_max == by_groups) {
        CHECK_THAT(m, Catch::Contains("work groups") &&
                          Catch::Contains(std::to_string(dev.props.limits.maxComputeWorkGroupCount[0])));
      } else {
        CHECK_THAT(m, Catch::Contains("device heap holds " + std::to_string(heap)));
      }
    }
    // Instance and device selection only: the buffers (n x 128 B) were never allocated or filled.
    CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 10.0);
  }
  SECTION("a size that fits is accepted and steps") {
    // Not n_max itself: on lavapipe that is 4.2M particles, 512 MiB of buffers zero-filled and
    // stepped on two shared cores; 65,536 particles (8 MiB) proves the same path.
    const std::uint32_t n = 65536;
    auto ps = seed_particles(scene);
    const Plan plan = build_plan(scene, n, PlanOptions{false});
    auto vk = validated_vulkan(plan);
    vk->set_state(initial_state(ps));  // 3000 live in a capacity of 65,536
    const StepScalars s = vk->step();
    CHECK(std::isfinite(s.dt));
    CHECK(vk->snapshot().particles.size() == ps.size());
    require_no_validation_messages(*vk);
  }
}

TEST_CASE("a device allocation that fails names what it was for and its size, and releases everything made before it",
          "[vulkan][faults]") {
  // Injected through VulkanOptions::memory_budget, which fails an allocation past it as the
  // device's own VK_ERROR_OUT_OF_DEVICE_MEMORY would: at the first allocation, and part of the
  // way through the buffers and the terrain's textures (resume_small.json: a terrain, an emitter,
  // the surface). Every object the backend had made by then is destroyed: the validation layer,
  // whose object tracker reports what is left when the device is destroyed, says nothing, up to
  // and including the device's destruction (its messages reach the sink after validation_messages
  // can no longer be asked for).
  const Scene scene = load_scene(FLUID_SOURCE_DIR "/tests/data/resume_small.json");
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(scene.capacity()), build_height_field(scene));
  std::vector<std::string> messages;
  std::vector<std::string> failed_at;
  {
    VulkanContextOptions co;
    co.validation = true;
    co.message_sink = [&](const std::string& m) { messages.push_back(m); };
    auto context = std::make_shared<VulkanContext>(co);
    const std::uint64_t need = plan.device_bytes();
    for (const std::uint64_t budget : {std::uint64_t{0}, need / 8, need / 3, need / 2, need * 9 / 10}) {
      VulkanOptions vo;
      vo.context = context;
      vo.memory_budget = budget;
      try {
        VulkanBackend vk(plan, vo);
        FAIL("a budget of " << budget << " B held the " << need << " B of the plan");
      } catch (const DeviceCapacityError& e) {
        const std::string m = e.what();
        INFO(m);
        CHECK(e.unavailable());
        CHECK_THAT(m, Catch::Contains("scene too large for the device: ") &&
                          Catch::Contains("bytes failed with VK_ERROR_OUT_OF_DEVICE_MEMORY") &&
                          Catch::Contains("of the memory budget's " + std::to_string(budget)));
        const auto name_start = m.find(": ") + 2, name_end = m.find(": allocating");
        REQUIRE(name_end != std::string::npos);
        failed_at.push_back(m.substr(name_start, name_end - name_start));
      }
    }
    // Room for all of it: the same context makes the backend and steps.
    VulkanOptions vo;
    vo.context = context;
    vo.memory_budget = 4 * plan.device_bytes() + (64u << 20);
    VulkanBackend vk(plan, vo);
    vk.set_state(initial_state(seed_particles(scene)));
    CHECK(std::isfinite(vk.step().dt));
    require_no_validation_messages(vk);
  }
  for (const auto& f : failed_at) UNSCOPED_INFO("failed at " << f);
  CHECK(failed_at.front() == "buffer '" + plan.buffers.front().name + "'");
  CHECK(std::set<std::string>(failed_at.begin(), failed_at.end()).size() >= 3);  // different places
  for (const auto& m : messages) UNSCOPED_INFO(m);
  CHECK(messages.empty());
}
