// The `run` command: scene -> backend -> outputs, with a progress bar and a one-line summary.
#include "backends.h"
#include "fluid/plan.h"
#include "fluid/scene.h"
#include "runner.h"
#if FLUID_HAVE_VULKAN
#include "fluid/vulkan_backend.h"
#endif

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>

#include <cstdio>
#include <filesystem>
#include <iostream>

namespace fluid {

namespace {

void progress_bar(std::uint64_t step, double t, double end) {
  static auto last = std::chrono::steady_clock::now();
  const auto now = std::chrono::steady_clock::now();
  if (now - last < std::chrono::milliseconds(100) && t < end) return;
  last = now;
  const double f = std::clamp(t / end, 0.0, 1.0);
  const int width = 30, filled = static_cast<int>(f * width);
  std::fprintf(stderr, "\r[%.*s%*s] %5.1f%%  t = %.4f / %.4f s  step %llu", filled,
               "##############################", width - filled, "", 100.0 * f, t, end,
               static_cast<unsigned long long>(step));
  std::fflush(stderr);
}

}  // namespace

int run_command(const std::string& scene_path, const std::string& backend_name, std::optional<std::uint64_t> steps,
                std::optional<double> time, const std::string& out_dir, bool validation, int device) {
  try {
    const Scene scene = load_scene(scene_path);
    const Plan plan = build_plan(scene, static_cast<std::uint32_t>(scene.capacity()), terrain_for(scene, backend_name, {validation, device}));
    auto backend = make_backend(backend_name, plan, {validation, device});
    backend->set_state(initial_state(seed_particles(scene)));

    RunConfig config;
    config.steps = steps;
    config.time = time;
    config.out_dir = out_dir.empty() ? (std::filesystem::path("out") / scene.name).string() : out_dir;
    const bool tty = isatty(STDERR_FILENO) == 1 && std::getenv("CI") == nullptr;
    if (tty) config.progress = progress_bar;
    const RunSummary s = run_simulation(*backend, config);
    if (tty) std::fprintf(stderr, "\n");
    const double ns = s.steps ? s.wall_time * 1e9 / (static_cast<double>(s.particles) * static_cast<double>(s.steps)) : 0.0;
    std::printf("%s: %s on %s, %llu particles, %llu steps, %.4f s simulated in %.2f s (%.1f ns/particle-step), "
                "max speed %.3f m/s, %llu NaN; outputs in %s\n",
                s.scene.c_str(), s.backend.c_str(), s.device.c_str(), static_cast<unsigned long long>(s.particles),
                static_cast<unsigned long long>(s.steps), s.simulated_time, s.wall_time, ns, s.max_speed,
                static_cast<unsigned long long>(s.nan_count), config.out_dir.c_str());
    return 0;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "fluidsim: invalid scene: %s\n", e.what());
    return 1;
#if FLUID_HAVE_VULKAN
  } catch (const NoVulkanDeviceError& e) {
    std::fprintf(stderr, "\nfluidsim: %s\n", e.what());
    return 3;
  } catch (const DeviceCapacityError& e) {
    std::fprintf(stderr, "\nfluidsim: %s\n", e.what());
    return 3;
#endif
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\nfluidsim: %s\n", e.what());
    return 4;
  }
}

}  // namespace fluid
