// fluidsim - the command-line simulator.
//   fluidsim run SCENE [--backend cpu|vulkan] [--steps N | --time T] [--out DIR] [--render]
#include "backends.h"
#include "fluid/plan.h"
#include "fluid/scene.h"
#if FLUID_HAVE_VULKAN
#include "fluid/vulkan_backend.h"
#endif

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

namespace fluid {
int plan_command(const std::string& scene_path);
int run_command(const std::string& scene_path, const std::string& backend, std::optional<std::uint64_t> steps,
                std::optional<double> time, const std::string& out_dir, bool validation, int device, bool render,
                bool warp);
}

int main(int argc, char** argv) {
  CLI::App app{"fluidsim: SPH liquid with height-map collision (GraphiCon 2012 method)"};
  app.require_subcommand(1);

  // The default: the first GPU backend built in.
#if FLUID_HAVE_VULKAN
  std::string scene, backend = "vulkan", out;
#elif FLUID_HAVE_D3D11
  std::string scene, backend = "d3d11", out;
#else
  std::string scene, backend = "cpu", out;
#endif
  std::optional<std::uint64_t> steps;
  std::optional<double> time;
  bool validation = false, render = false, warp = false;
  int device = -1;
  auto* run = app.add_subcommand("run", "simulate a scene and write its outputs");
  run->add_option("scene", scene, "scene file (JSON)")->required();
  run->add_option("--backend", backend, "cpu (double-precision reference), vulkan, vulkan-hlsl or d3d11 (those built in)")
      ->check(CLI::IsMember(fluid::backend_names()));
  auto* o_steps = run->add_option("--steps", steps, "number of time steps to run")->check(CLI::PositiveNumber);
  run->add_option("--time", time, "simulated seconds to run (default: the scene's time.duration)")
      ->check(CLI::PositiveNumber)
      ->excludes(o_steps);
  run->add_option("--out", out, "output folder (default: out/<scene name>)");
  run->add_flag("--validation", validation, "Vulkan: enable the Khronos validation layer");
  run->add_option("--device", device, "Vulkan: physical device index (default: the best); D3D11: DXGI adapter index");
  run->add_flag("--warp", warp, "D3D11: the WARP software device instead of a hardware adapter");
  run->add_flag("--render", render,
                "write a picture per output, frame_NNNNN.png (the scene's render settings; needs a Vulkan device, "
                "also with --backend cpu)");

  std::string plan_scene;
  auto* plan = app.add_subcommand("plan", "print the passes, shader variants and buffers a scene needs");
  plan->add_option("scene", plan_scene, "scene file (JSON)")->required();

  CLI11_PARSE(app, argc, argv);
  if (*run) return fluid::run_command(scene, backend, steps, time, out, validation, device, render, warp);
  if (*plan) return fluid::plan_command(plan_scene);
  return 2;
}
