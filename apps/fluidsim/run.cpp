// The `run` command: scene -> backend -> outputs, with a progress bar and a one-line summary.
#include "exit_codes.h"
#include "scene_arg.h"
#include "fluid/emitters.h"
#include "fluid/plan.h"
#include "fluid/policy.h"
#include "fluid/scene.h"
#include "fluid/simulation.h"
#if FLUID_HAVE_VULKAN
#include "fluid/scene_render.h"
#endif

#if defined(_WIN32)
#include <io.h>
#define isatty _isatty
#define STDERR_FILENO 2
#else
#include <unistd.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

namespace fluid {

namespace {

void progress_bar(std::uint64_t step, double t, double end) {
  static auto last = std::chrono::steady_clock::now();
  const auto now = std::chrono::steady_clock::now();
  if (now - last < std::chrono::milliseconds(100) && t < end) return;
  last = now;
  const double f = std::clamp(t / end, 0.0, 1.0);
  const int width = 30, filled = static_cast<int>(f * width);
  std::fprintf(stderr, "\r[%.*s%*s] %5.1f%%  t = %.4f / %.4f s  step %llu", filled, "##############################",
               width - filled, "", 100.0 * f, t, end, static_cast<unsigned long long>(step));
  std::fflush(stderr);
}

// Without a terminal: a line on stderr at most every 10 s of wall time.
void progress_lines(std::uint64_t step, double t, double end) {
  static auto last = std::chrono::steady_clock::now();
  const auto now = std::chrono::steady_clock::now();
  if (now - last < std::chrono::seconds(10)) return;
  last = now;
  std::fprintf(stderr, "fluidsim: t = %.4f / %.4f s (%.0f%%), step %llu\n", t, end,
               100.0 * std::clamp(t / end, 0.0, 1.0), static_cast<unsigned long long>(step));
}

// SIGINT and SIGTERM during a run: the run stops after the step under way (its files complete),
// and says how to go on from its last checkpoint; a second signal ends the process at once.
volatile std::sig_atomic_t g_stop_signal = 0;
void on_stop_signal(int sig) {
  g_stop_signal = sig;
  std::signal(sig, SIG_DFL);
}

const char* signal_name(int sig) { return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal"; }

}  // namespace

// A fixed step above the adaptive bound at t = 0 is accepted, with one line on stderr.
void warn_fixed_dt(const Scene& scene) {
  if (!scene.time.dt) return;
  const DtBound b = dt_bounds(scene);
  if (*scene.time.dt > b.dt())
    std::fprintf(
        stderr,
        "fluidsim: warning: time.dt = %.4g s is above the adaptive step's bound %.4g s at t = 0 (set by the %s "
        "term); the run may blow up\n",
        *scene.time.dt, b.dt(), b.term());
}

// A large run's cost, one line on stderr before its first step (kLargeParticles particles or
// more, or kLargeOutputBytes of particle files in all): the particles, the device memory (and
// the CPU reference's host memory), the files an output writes and in all, and the fewest steps
// (the bound at rest; a moving liquid's steps are shorter).
constexpr std::uint64_t kLargeParticles = 250000;
constexpr double kLargeOutputBytes = 1024.0 * 1024.0 * 1024.0;
constexpr double kParticleFileBytes = 76.0;  // a particle's share of its PLY (32 B) and VTP (44 B)
void print_cost(const Scene& scene, const Plan& plan, bool cpu, double end_time) {
  const double n = plan.n_particles;
  const double outputs = std::floor(end_time / scene.output.every + 1e-9) + 1.0;
  const double per_output = scene.output.particles ? n * kParticleFileBytes : 0.0;
  if (n < static_cast<double>(kLargeParticles) && per_output * outputs < kLargeOutputBytes) return;
  const double dt = scene.time.dt ? *scene.time.dt : dt_bound(scene);
  char host[96] = "";
  if (cpu)
    std::snprintf(host, sizeof host, ", the CPU reference about %.2f GiB of host memory",
                  static_cast<double>(cpu_reference_bytes(plan.n_particles)) / (1024.0 * 1024.0 * 1024.0));
  std::fprintf(stderr,
               "fluidsim: a large run: %.0f particles, %.1f MiB of device memory%s; %.0f MB of particle files an "
               "output (PLY and VTP)%s, %.0f outputs to t = %g s, %.2f GB in all; at least %.0f steps (dt %.3g ms%s)\n",
               n, static_cast<double>(plan.device_bytes()) / (1024.0 * 1024.0), host, per_output / 1e6,
               scene.output.surface ? " and the surface's" : "", outputs, end_time, per_output * outputs / 1e9,
               std::ceil(end_time / dt - 1e-9), dt * 1e3, scene.time.dt ? ", fixed" : ", the bound at rest");
}

// An emitter whose rate makes its stream more than 10% denser or thinner than rho_0 (for its
// disc and speed) is accepted, with one line on stderr naming the rate that fits.
void warn_emitter_rates(const Scene& scene) {
  for (std::size_t i = 0; i < scene.emitters.size(); ++i) {
    const Emitter& e = scene.emitters[i];
    const double fit = rest_density_rate(e, scene.fluid.spacing), ratio = e.rate / fit;
    if (ratio > 1.1 || ratio < 1.0 / 1.1)
      std::fprintf(stderr,
                   "fluidsim: warning: emitters[%zu].rate = %.6g particles/s makes its stream %.0f%% %s than rho_0 "
                   "(%u points on its disc of radius %.4g m at fluid.spacing %.4g m, speed %.4g m/s); %.6g fits\n",
                   i, e.rate, 100.0 * std::abs(ratio - 1.0), ratio > 1.0 ? "denser" : "thinner",
                   disc_points(e, scene.fluid.spacing), e.radius, scene.fluid.spacing, e.speed, fit);
  }
}

// `fluidsim plan SCENE`: what the core builds for a scene, before any device is touched.
int plan_command(const std::string& scene_path) {
  return with_exit_codes([&] {
    const Plan plan = Simulation::plan_for(load_scene_arg(scene_path));  // as every backend gets it, terrain baked
    const Scene& scene = plan.scene;
    std::printf("scene %s: %u particle slots (%zu seeded), grid %ux%ux%u cells of %.4g m, h = %.4g m\n",
                scene.name.c_str(), plan.n_particles, seed_particles(scene).size(), plan.grid.dims.x, plan.grid.dims.y,
                plan.grid.dims.z, plan.grid.cell_size, scene.h());
    std::printf("pressure force: %s (%s), particle mass %.4g kg\n", pressure_force_name(scene.fluid.pressure_force),
                scene.fluid.pressure_force == PressureForce::Paper
                    ? "poly6 density, eq. 11"
                    : "cubic spline density, symmetric p_i/rho_i^2 + p_j/rho_j^2",
                scene.particle_mass());
    if (scene.fluid.surface_tension > 0.0 || scene.boundary.adhesion > 0.0)
      std::printf("surface tension gamma = %g, adhesion beta = %g (Akinci et al. 2013)\n", scene.fluid.surface_tension,
                  scene.boundary.adhesion);
    if (!plan.terrain.empty())
      std::printf("terrain: %ux%u texels of %.4g x %.4g m\n", plan.terrain.nx, plan.terrain.nz, plan.terrain.texel().x,
                  plan.terrain.texel().y);
    const auto print_pass = [&](const PassDesc& p) {
      const bool indirect = p.domain == Domain::MarkedBricks || p.domain == Domain::MarkedCorners ||
                            p.domain == Domain::SolveParticles || p.domain == Domain::SolveCheck ||
                            p.domain == Domain::SolveCells;
      if (p.domain == Domain::MarkedCorners)
        std::printf("  %-22s shader %-20s <=%6llu points         binds", p.name.c_str(), shader_stem(p.shader),
                    static_cast<unsigned long long>(plan.threads(p.domain)));
      else
        std::printf("  %-22s shader %-20s %s%6u groups of %3u  binds", p.name.c_str(), shader_stem(p.shader),
                    indirect ? "<=" : "  ", plan.groups(p), p.group_size);
      for (const Binding& b : p.bindings) {
        const char* access = b.access == Access::Uniform   ? "u"
                             : b.access == Access::Read    ? "r"
                             : b.access == Access::Sampled ? "s"
                                                           : "rw";
        // With the Direct3D 11 register (Binding::reg): a pass's UAVs are u0, u1, ...
        const bool sampler = plan.buffer(b.buffer).kind == ResourceKind::Sampler;
        const char file = b.access == Access::Uniform ? 'b' : b.access == Access::ReadWrite ? 'u' : sampler ? 's' : 't';
        std::printf(" %s:%s/%c%u", plan.buffer(b.buffer).name.c_str(), access, file, b.reg);
        if (b.format != TexelFormat::None) std::printf("(%s)", format_name(b.format));  // a view of its own
      }
      std::printf("\n");
    };
    // The boundary samples (boundary.h): the box's walls and, with a terrain, the ground's.
    {
      const BoundarySamples& bs = plan.boundary;
      const std::uint64_t bytes =
          plan.buffer(ResourceId::Boundary).bytes() + plan.buffer(ResourceId::BoundaryStart).bytes() +
          plan.buffer(ResourceId::BoundaryCount).bytes() + plan.buffer(ResourceId::BoundaryNear).bytes() +
          plan.buffer(ResourceId::BoundaryPressure).bytes();
      if (!plan.scene.boundary.particles)
        std::printf("\nboundary samples: none (boundary.particles is off: collision only)\n");
      else
        std::printf(
            "\nboundary samples: %zu (box walls %zu%s), friction mu_b = %g Pa s; %llu B with their cell "
            "ranges and pressures, %.1f B a particle slot\n",
            bs.positions.size(), bs.box,
            plan.terrain.empty() ? "" : (", terrain " + std::to_string(bs.terrain)).c_str(),
            plan.scene.boundary.viscosity, static_cast<unsigned long long>(bytes),
            static_cast<double>(bytes) / plan.n_particles);
    }
    std::printf("\npasses (one step; each binding as buffer:access/Direct3D 11 register):\n");
    for (std::size_t i = 0; i < plan.passes.size(); ++i) {
      // A DFSPH solve's iterations: its passes recorded up to max_iterations times, dispatched
      // (indirectly, "<=") until the solve's check on the device ends them.
      for (const PassLoop& loop : plan.loops)
        if (loop.begin == i)
          std::printf("  -- up to %u iterations of the %zu passes below, until the check ends them --\n", loop.count,
                      loop.end - loop.begin);
      print_pass(plan.passes[i]);
      for (const PassLoop& loop : plan.loops)
        if (loop.end == i + 1) std::printf("  -- end of the iterations --\n");
    }
    if (plan.has_surface()) {
      std::printf(
          "\nsurface passes (per output; grid %ux%ux%u cells of %.4g m, %u bricks of %d^3 corners; "
          "'<=' an indirect dispatch over the marked bricks):\n",
          plan.surface_grid.dims.x, plan.surface_grid.dims.y, plan.surface_grid.dims.z, plan.surface_grid.cell,
          plan.bricks(), FLUID_BRICK);
      for (const PassDesc& p : plan.surface_passes) print_pass(p);
      std::printf("geometry-shader route (after surface_field; a draw of one point per corner):\n");
      print_pass(plan.surface_geometry);
    } else {
      std::printf("\nno surface passes (output.surface is off)\n");
    }
    std::printf("\nbuffers:\n");
    for (const BufferDesc& b : plan.buffers)
      if (b.is_buffer())
        std::printf("  %-17s %10llu x %3u B = %12llu B%s%s%s\n", b.name.c_str(),
                    static_cast<unsigned long long>(b.count), b.element_size,
                    static_cast<unsigned long long>(b.bytes()), is_per_particle(b.id) ? "  (per particle)" : "",
                    b.kind == ResourceKind::Typed ? "  typed, " : "",
                    b.kind == ResourceKind::Typed ? format_name(b.format) : "");
    // With a terrain: its maps as textures, read through a sampler (none without a terrain).
    if (std::any_of(plan.buffers.begin(), plan.buffers.end(), [](const BufferDesc& b) { return !b.is_buffer(); }))
      std::printf("textures and samplers:\n");
    for (const BufferDesc& b : plan.buffers)
      if (b.kind == ResourceKind::Texture2D)
        std::printf("  %-17s texture 2D %ux%u %s, %u B a texel = %12llu B\n", b.name.c_str(), b.width, b.height,
                    format_name(b.format), b.element_size, static_cast<unsigned long long>(b.bytes()));
    for (const BufferDesc& b : plan.buffers)
      if (b.kind == ResourceKind::Sampler)
        std::printf("  %-17s sampler: point, clamp to edge, LOD 0\n", b.name.c_str());
    std::printf("total device memory: %llu B (%.2f MiB)\n", static_cast<unsigned long long>(plan.device_bytes()),
                static_cast<double>(plan.device_bytes()) / (1024.0 * 1024.0));
    std::printf(
        "device memory per particle: %llu B in the per-particle buffers; %.1f B with the grid, the boundary "
        "samples%s (the total over %u particles)\n",
        static_cast<unsigned long long>(plan.particle_bytes()),
        static_cast<double>(plan.device_bytes()) / plan.n_particles, plan.has_surface() ? " and the surface" : "",
        plan.n_particles);
    return 0;
  });
}

int run_command(const std::string& scene_path, const std::string& backend_name, std::optional<std::uint64_t> steps,
                std::optional<double> time, const std::string& out_dir, bool validation, int device, bool render,
                bool warp, const std::string& shader_dir, const std::string& resume_dir) {
  return with_exit_codes(
      [&] {
        const Scene scene = load_scene_arg(scene_path);
        warn_fixed_dt(scene);
        warn_emitter_rates(scene);
        SimulationOptions so;
        so.backend = backend_name;
        so.backend_options = {validation, device, warp, shader_dir};
        // Fault injection for the tests (docs/tests.md, "Faults"): a Vulkan device lost at the
        // n-th submission.
        if (const char* lose = std::getenv("FLUID_FAULT_LOSE_DEVICE_AT"))
          so.backend_options.vulkan_lose_device_at = std::stoull(lose);
        so.surface = scene.output.surface || (render && scene.render.surface);  // the surface passes only if used
#if FLUID_HAVE_VULKAN
        // With --render, one Vulkan device for the pictures, the terrain's bake and a Vulkan backend.
        if (render) {
          VulkanContextOptions co;
          co.validation = validation;
          co.device_index = device;
          co.app_name = "fluidsim";
          co.no_device_hint = kPictureNoDeviceHint;
          so.backend_options.vulkan_context = std::make_shared<VulkanContext>(co);
        }
#endif
        Simulation sim(scene, so);
        print_cost(scene, sim.plan(), backend_name == "cpu", time.value_or(scene.time.duration));
        RunConfig config;
        config.out_dir = !resume_dir.empty() ? resume_dir
                         : out_dir.empty()   ? (std::filesystem::path("out") / scene.name).string()
                                             : out_dir;
        config.resume = !resume_dir.empty();
#if FLUID_HAVE_VULKAN
        // Made before the first step: without a device the run stops before it starts.
        std::unique_ptr<SceneRenderer> renderer;
        double render_ms = 0.0;
        std::uint64_t frames = 0;
        if (render) {
          // A Vulkan backend on the renderer's device: when no file needs the mesh, the surface is
          // drawn from the backend's own buffers, not read back for the picture.
          // (A smoothed mesh, surface.mesh_smoothing, is made on the host.)
          const bool on_device = sim.backend().has_device_buffers() && !scene.output.surface && scene.render.surface &&
                                 scene.surface.mesh_smoothing == 0;
          // Otherwise a Vulkan backend keeps the device to itself and the pictures get one of their
          // own: on lavapipe, once a device has drawn, its compute timestamps no longer measure the
          // passes (summary.json's pass_ms read 0.02-0.04 ms for every pass; limits.md).
          VulkanOptions vo;
          vo.validation = validation;
          vo.device_index = device;
          if (on_device || !sim.backend().has_device_buffers()) vo.context = so.backend_options.vulkan_context;
          renderer = std::make_unique<SceneRenderer>(scene.render.width, scene.render.height, vo);
          config.frame_surface = scene.render.surface && !on_device;
          config.frame = [&, on_device](std::uint64_t index, const Snapshot& snap, const SurfaceMesh* surface) {
            RenderInput in = scene_render_input(scene, &sim.plan().terrain, surface, &snap.particles);
            Backend::DeviceBuffers liquid;
            if (on_device) {
              liquid = sim.backend().surface_on_device();
              in.device = &liquid;
              in.particles = nullptr;  // drawn from the device's particle buffer too
            }
            const Image img = renderer->render(in);
            render_ms += renderer->last_render_ms();
            ++frames;
            char name[64];
            std::snprintf(name, sizeof name, "frame_%05llu.png", static_cast<unsigned long long>(index));
            write_png((std::filesystem::path(config.out_dir) / name).string(), img);
          };
        }
#else
        if (render) throw std::runtime_error("--render needs the Vulkan backend, which this build leaves out");
#endif
        config.steps = steps;
        config.time = time;
        const bool tty = isatty(STDERR_FILENO) == 1 && std::getenv("CI") == nullptr;
        if (tty) config.progress = progress_bar;
        else config.progress = progress_lines;
        g_stop_signal = 0;
        std::signal(SIGINT, on_stop_signal);
        std::signal(SIGTERM, on_stop_signal);
        config.stop = [] { return g_stop_signal != 0; };
        const RunSummary s = [&] {
          try {
            return sim.run(config);
          } catch (const DeviceError&) {
            // A device lost or failing mid-run: what was written is whole (atomic files), and the
            // last output's checkpoint goes on from there.
            if (std::filesystem::exists(std::filesystem::path(config.out_dir) / kCheckpointFile))
              std::fprintf(stderr,
                           "%sfluidsim: the outputs to the last checkpoint in %s are complete; go on with: fluidsim "
                           "run %s --resume %s%s\n",
                           tty ? "\n" : "", config.out_dir.c_str(), scene_path.c_str(), config.out_dir.c_str(),
                           scene_sets().empty() ? "" : " (and the same --set options)");
            throw;
          }
        }();
        std::signal(SIGINT, SIG_DFL);
        std::signal(SIGTERM, SIG_DFL);
        if (tty) std::fprintf(stderr, "\n");
        if (s.interrupted) {
          const int sig = g_stop_signal;
          std::fprintf(stderr,
                       "fluidsim: stopped by %s at step %llu (t = %.6g s); the outputs to t = %.6g s and their "
                       "checkpoint are complete; go on with: fluidsim run %s --resume %s\n",
                       signal_name(sig), static_cast<unsigned long long>(s.steps), s.simulated_time, s.last_output_time,
                       scene_path.c_str(), config.out_dir.c_str());
          return 128 + sig;
        }
        if (s.resumed_from_step)
          std::printf("resumed from the checkpoint at step %llu in %s\n",
                      static_cast<unsigned long long>(*s.resumed_from_step), config.out_dir.c_str());
        const double ns =
            s.steps ? s.wall_time * 1e9 / (static_cast<double>(s.particles) * static_cast<double>(s.steps)) : 0.0;
        std::printf(
            "%s: %s on %s, %llu particles, %llu steps, %.4f s simulated in %.2f s (%.1f ns/particle-step), "
            "max speed %.3f m/s, %llu NaN; outputs in %s\n",
            s.scene.c_str(), s.backend.c_str(), s.device.c_str(), static_cast<unsigned long long>(s.particles),
            static_cast<unsigned long long>(s.steps), s.simulated_time, s.wall_time, ns, s.max_speed,
            static_cast<unsigned long long>(s.nan_count), config.out_dir.c_str());
#if FLUID_HAVE_VULKAN
        if (frames > 0)
          std::printf("%llu frames of %ux%u rendered on %s, %.1f ms each (draw and readback)\n",
                      static_cast<unsigned long long>(frames), scene.render.width, scene.render.height,
                      renderer->device_name().c_str(), render_ms / static_cast<double>(frames));
#endif
        return 0;
      },
      true);
}

}  // namespace fluid
