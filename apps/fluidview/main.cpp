// fluidview - the simulation in a window: the scene renderer's drawing (scene_draw.h) into a
// GLFW window's Vulkan swapchain while a backend steps, with the per-pass times on screen. One
// Vulkan device for the whole session (swapchain.h): the window's, shared by the simulation's
// Vulkan backend and the height-map bake.
//
//   fluidview SCENE [--backend cpu|vulkan|d3d11] [--frames N [--screenshot FILE]] [--validation] [--device I]
//
// Left drag orbits, right drag pans, the wheel zooms; Space pauses, N steps once (paused), R
// resets, S / P / T toggle the surface, the particles and the terrain, Esc quits (input.h). It
// plays in simulated real time where the device allows: each frame takes as many steps as the
// simulated time needs to keep up with the wall clock, within 33 ms of stepping, and extracts the
// surface once; the steps a frame and the real-time ratio are on screen. With
// --frames it runs N frames (one step each) and exits; with --screenshot too, the last frame is
// written as a PNG. Exit codes as fluidsim's: 0 done, 1 invalid scene, 3 no display or no usable
// Vulkan device, 4 any other failure.
#include "fluid/camera.h"
#include "fluid/image.h"
#include "fluid/plan.h"
#include "fluid/policy.h"
#include "fluid/scene.h"
#include "fluid/scene_render.h"
#include "fluid/simulation.h"
#include "input.h"
#include "overlay.h"
#include "swapchain.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace fluid::view {
namespace {

// The wall time a frame may spend stepping, so that the window answers its input while a slow
// device falls behind real time.
constexpr std::chrono::milliseconds kStepBudget{33};

std::string glfw_error;
void on_glfw_error(int, const char* description) { glfw_error = description ? description : "unknown GLFW error"; }

struct Options {
  std::string scene, backend = "vulkan", screenshot;
  std::optional<std::uint64_t> frames;
  bool validation = false;
  int device = -1;
};

struct GlfwSession {
  GlfwSession() {
    glfwSetErrorCallback(on_glfw_error);
    if (!glfwInit())
      throw NoDisplayError("cannot open a window: " + glfw_error +
                           " (is DISPLAY set? without a screen, run under xvfb-run for a virtual one)");
  }
  ~GlfwSession() { glfwTerminate(); }
};

int view(const Options& opt) {
  const Scene scene = load_scene(opt.scene);
  SimulationOptions so;
  so.backend = opt.backend;
  so.backend_options = {opt.validation, opt.device};
  so.surface = true;  // S toggles the surface at any time: its passes are always there
  check_backend_name(so.backend);

  GlfwSession glfw;
  if (!glfwVulkanSupported())
    throw DeviceError("GLFW finds no Vulkan loader" + std::string(kNoDeviceHint), DeviceError::Kind::Unavailable);
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  const std::string title = "fluidview - " + scene.name;
  GLFWwindow* window = glfwCreateWindow(static_cast<int>(scene.render.width), static_cast<int>(scene.render.height),
                                        title.c_str(), nullptr, nullptr);
  if (!window) throw NoDisplayError("cannot open a window: " + glfw_error);
  struct WindowGuard {
    GLFWwindow* w;
    ~WindowGuard() { glfwDestroyWindow(w); }
  } window_guard{window};

  // One device for the session: the window's, on which the simulation (a Vulkan backend) runs and
  // a "gpu" terrain is baked too.
  const WindowDevice device = open_window_device(window, opt.validation, opt.device);
  Swapchain viewer(window, device);
  so.backend_options.vulkan_context = device.context;
  Simulation sim(scene, so);
  const Plan& plan = sim.plan();
  Backend* const backend = &sim.backend();

  Controls controls;
  controls.orbit = Orbit::from(scene_camera(scene));
  controls.show_surface = scene.render.surface;
  controls.show_particles = scene.render.particles;
  controls.show_terrain = scene.render.terrain;
  attach_controls(window, &controls);

  // The run as fluidsim starts it: the seeded particles, the emitters' due ones with each step
  // (the Simulation's clock).
  std::string status;
  const auto reset = [&] {
    sim.reset();
    backend->reset_timings();
    status.clear();
  };
  reset();

  // A Vulkan backend runs on the window's device: the liquid is drawn from its own buffers (no
  // readback); the CPU reference's (and a D3D11 backend's) is read back and uploaded each frame.
  // A smoothed mesh (surface.mesh_smoothing) is the host's: then the frame draws the mesh read back.
  const bool on_device = backend->has_device_buffers() && scene.surface.mesh_smoothing == 0;
  const RenderInput base = scene_render_input(scene, &plan.terrain, nullptr, nullptr);
  const double speed_limit = 10.0 * base.speed_max;
  double fps = 0.0, frame_ms = 0.0, realtime = 0.0;
  std::uint64_t steps_at_frame = 0;
  auto last = std::chrono::steady_clock::now();
  std::uint64_t frame = 0;
  std::optional<Image> shot;
  while (!glfwWindowShouldClose(window) && !controls.quit) {
    const bool last_frame = opt.frames && frame + 1 >= *opt.frames;
    glfwPollEvents();
    if (controls.reset) {
      controls.reset = false;
      reset();
    }
    const bool automatic = opt.frames.has_value();  // --frames: every frame steps, whatever the keys
    // The last frame may still read the simulation's buffers: done before the next step writes them.
    viewer.wait_idle_frame();
    // Simulated real time: as many steps as it takes for the simulated time to keep up with the
    // wall clock since the last frame (at most 0.1 s of it), within a stepping budget of
    // kStepBudget a frame so that the window stays responsive; one step for N (step once) and
    // for --frames (a fixed count, for scripted runs).
    const bool running = (automatic || !controls.paused || controls.step_once) && status.empty();
    const double t_frame = sim.time();
    const auto step_start = std::chrono::steady_clock::now();
    const double want = running ? std::min(0.1, std::max(frame_ms, 1.0) / 1000.0) : 0.0;
    for (bool first = true; running && status.empty(); first = false) {
      const bool one = automatic || controls.step_once;
      if (!first &&
          (one || sim.time() - t_frame >= want || std::chrono::steady_clock::now() - step_start >= kStepBudget))
        break;
      const StepScalars s = sim.step();
      if (!std::isfinite(s.dt) || s.dt <= 0.0 || !std::isfinite(s.max_speed) || s.max_speed > speed_limit) {
        status = "stopped: the simulation blew up at step " + std::to_string(sim.steps()) + " (max speed " +
                 fixed(s.max_speed, 2) + " m/s); R resets";
        controls.paused = true;
      }
    }
    controls.step_once = false;
    const std::uint64_t steps_this_frame = sim.steps() - steps_at_frame;
    steps_at_frame = sim.steps();

    std::optional<Snapshot> snap;
    std::optional<SurfaceMesh> mesh;
    Backend::DeviceBuffers on_gpu;
    std::size_t particles = 0;
    if (on_device) {
      on_gpu = controls.show_surface ? backend->surface_on_device() : backend->particles_on_device();
      particles = on_gpu.particle_count;
    } else {
      snap = backend->snapshot();
      if (controls.show_surface) mesh = backend->extract_surface();
      particles = snap->particles.size();
    }
    RenderInput in = base;
    in.camera = controls.orbit.camera();
    in.surface = mesh ? &*mesh : nullptr;
    in.particles = snap ? &snap->particles : nullptr;
    in.device = on_device ? &on_gpu : nullptr;
    in.show_surface = controls.show_surface;
    in.show_particles = controls.show_particles;
    in.show_terrain = controls.show_terrain;

    std::vector<std::string> lines;
    lines.push_back(scene.name + "   t = " + fixed(sim.time(), 4) + " s   step " + std::to_string(sim.steps()) + "   " +
                    std::to_string(particles) + " particles   " +
                    (status.empty() ? (controls.paused && !automatic ? "paused" : "running") : status));
    lines.push_back(fixed(fps, 1) + " FPS (" + fixed(frame_ms, 0) + " ms a frame)   " +
                    std::to_string(steps_this_frame) + " steps a frame   real time x" + fixed(realtime, 2) + "   " +
                    backend->name() + " on " + backend->device_name() +
                    (on_device ? ", drawn from its own buffers" : ", drawn on " + viewer.device_name()));
    lines.push_back("drag: orbit  right drag: pan  wheel: zoom  Space: pause  N: step  R: reset");
    lines.push_back("S: surface " + std::string(controls.show_surface ? "on" : "off") + "  P: particles " +
                    (controls.show_particles ? "on" : "off") + "  T: terrain " +
                    (controls.show_terrain ? "on" : "off") + "  Esc: quit");
    std::vector<vk::OverlayVertex> overlay;
    const float scale = 1.25f;
    add_text(overlay, 12.0f, 12.0f, scale, lines);
    // The passes' mean milliseconds per run, in the bottom-left corner.
    std::vector<std::string> passes{"pass\tms (mean)"};
    for (const PassTiming& p : backend->pass_timings()) passes.push_back(p.name + "\t" + fixed(p.mean_ms(), 3));
    const float passes_height = scale * kLineHeight * static_cast<float>(passes.size()) + 10.0f;
    add_text(overlay, 12.0f, static_cast<float>(viewer.extent().height) - passes_height - 6.0f, scale, passes);

    viewer.draw().update(in);
    viewer.draw().set_overlay(overlay, viewer.extent());
    const bool want_shot = last_frame && !opt.screenshot.empty();
    if (want_shot) shot.emplace();
    if (!viewer.frame(want_shot ? &*shot : nullptr)) {
      if (want_shot) shot.reset();
      glfwWaitEventsTimeout(0.05);
      if (!automatic) continue;
    }

    const auto now = std::chrono::steady_clock::now();
    frame_ms = std::chrono::duration<double, std::milli>(now - last).count();
    last = now;
    fps = frame_ms > 0.0 ? 0.8 * fps + 0.2 * 1000.0 / frame_ms : fps;
    // Simulated seconds per wall second over this frame, smoothed like the FPS.
    if (frame_ms > 0.0) realtime = 0.8 * realtime + 0.2 * (sim.time() - t_frame) / (frame_ms / 1000.0);
    ++frame;
    if (opt.frames && frame >= *opt.frames) break;
  }
  viewer.wait_idle_frame();
  if (!opt.screenshot.empty()) {
    if (!shot) throw std::runtime_error("no frame was drawn, so there is no screenshot (was the window minimised?)");
    write_png(opt.screenshot, *shot);
    std::printf("fluidview: %s: %llu frames, %llu steps, t = %.4f s; screenshot %ux%u written to %s\n",
                scene.name.c_str(), static_cast<unsigned long long>(frame),
                static_cast<unsigned long long>(sim.steps()), sim.time(), shot->width, shot->height,
                opt.screenshot.c_str());
  }
  return 0;
}

}  // namespace
}  // namespace fluid::view

int main(int argc, char** argv) {
  CLI::App app{"fluidview: the SPH liquid in a window (Vulkan)"};
  fluid::view::Options opt;
  app.add_option("scene", opt.scene, "scene file (JSON)")->required();
  app.add_option("--backend", opt.backend,
                 "simulation backend: cpu (the double-precision reference), vulkan, or d3d11 where built (Windows; "
                 "drawn with Vulkan either way)")
      ->check(CLI::IsMember(fluid::backend_names()));
  auto* frames = app.add_option("--frames", opt.frames, "run this many frames (one step each), then exit")
                     ->check(CLI::PositiveNumber);
  app.add_option("--screenshot", opt.screenshot, "write the last frame to this PNG file (needs --frames)")
      ->needs(frames);
  app.add_flag("--validation", opt.validation, "enable the Khronos validation layer");
  app.add_option("--device", opt.device, "Vulkan physical device index (default: the best)");
  CLI11_PARSE(app, argc, argv);
  try {
    return fluid::view::view(opt);
  } catch (const fluid::SceneError& e) {
    std::fprintf(stderr, "fluidview: invalid scene: %s\n", e.what());
    return 1;
  } catch (const fluid::view::NoDisplayError& e) {
    std::fprintf(stderr, "fluidview: %s\n", e.what());
    return 3;
  } catch (const fluid::DeviceError& e) {
    std::fprintf(stderr, "fluidview: %s\n", e.what());
    return e.unavailable() ? 3 : 4;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fluidview: %s\n", e.what());
    return 4;
  }
}
