// fluidsim - the command-line simulator.
//   fluidsim run SCENE [--backend cpu|vulkan] [--steps N | --time T] [--out DIR | --resume DIR] [--render]
//   fluidsim stability SCENE [--backend B] [--k-values ... --factors ... | --density-errors ... --cfl-values ...]
//                            [--time T] [--out DIR]
#include "fluid/backends.h"
#include "fluid/plan.h"
#include "fluid/scene.h"
#include "exit_codes.h"
#include "scene_arg.h"
#include "validation.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <optional>
#include <vector>

namespace fluid {
int plan_command(const std::string& scene_path);
int compare_command(const std::string& scene_path, const std::string& ref_dir, const std::string& got_dir);
int surface_command(const std::string& scene_path, const std::string& ply_path, std::optional<bool> anisotropic,
                    std::optional<double> smoothing, std::optional<double> max_stretch,
                    std::optional<std::uint32_t> mesh_smoothing, const std::string& out_path,
                    const std::string& png_path);
int run_command(const std::string& scene_path, const std::string& backend, std::optional<std::uint64_t> steps,
                std::optional<double> time, const std::string& out_dir, bool validation, int device, bool render,
                bool warp, const std::string& shader_dir, const std::string& resume_dir);
int stability_command(const std::string& scene_path, const std::string& backend, std::vector<double> ks,
                      std::vector<double> factors, std::vector<double> etas, std::vector<double> cfls,
                      std::optional<double> time, std::uint64_t max_steps, const std::string& out_dir, bool validation,
                      int device);
int accuracy_command(const std::string& scene_path, const AccuracyOptions& options, const std::string& out_dir);
int validate_command(const std::string& scene_path, const std::string& kind, const ValidationOptions& options,
                     const std::string& out_dir);
}  // namespace fluid

int main(int argc, char** argv) {
  CLI::App app{"fluidsim: SPH liquid with height-map collision (GraphiCon 2012 method)"};
  app.require_subcommand(1);
  // Before or after the command: fluidsim run SCENE --set fluid.spacing=0.01 --set fluid.solver=dfsph
  app.fallthrough();
  app.add_option("--set", fluid::scene_sets(),
                 "FIELD=VALUE: override a scene field (a dotted path, e.g. fluid.spacing=0.01, blocks.0.max=[1,1,1], "
                 "fluid.solver=dfsph); may be repeated")
      ->type_name("FIELD=VALUE");

  // The default: the first GPU backend built in.
#if FLUID_HAVE_VULKAN
  std::string scene, backend = "vulkan", out;
#elif FLUID_HAVE_D3D11
  std::string scene, backend = "d3d11", out;
#else
  std::string scene, backend = "cpu", out;
#endif
  std::string shader_dir;
  std::optional<std::uint64_t> steps;
  std::optional<double> time;
  bool validation = false, render = false, warp = false;
  int device = -1;
  auto* run = app.add_subcommand("run", "simulate a scene and write its outputs");
  run->add_option("scene", scene, "scene file (JSON)")->required();
  run->add_option("--backend", backend, "cpu (double-precision reference), vulkan or d3d11 (those built in)")
      ->check(CLI::IsMember(fluid::backend_names()));
  auto* o_steps = run->add_option("--steps", steps, "number of time steps to run")->check(CLI::PositiveNumber);
  run->add_option("--time", time, "simulated seconds to run (default: the scene's time.duration)")
      ->check(CLI::PositiveNumber)
      ->excludes(o_steps);
  std::string resume_dir;
  auto* o_out = run->add_option("--out", out, "output folder (default: out/<scene name>)");
  run->add_option("--resume", resume_dir,
                  "continue the run whose output folder is DIR from its last checkpoint, writing the later outputs "
                  "there (--steps / --time: the run's total)")
      ->excludes(o_out);
  run->add_flag("--validation", validation, "Vulkan: enable the Khronos validation layer");
  run->add_option("--device", device, "Vulkan: physical device index (default: the best); D3D11: DXGI adapter index");
  run->add_flag("--warp", warp, "D3D11: the WARP software device instead of a hardware adapter");
  run->add_option("--shader-dir", shader_dir,
                  "D3D11: a folder of <stem>.dxbc files that replace the shaders compiled at build time (development)")
      ->check(CLI::ExistingDirectory);
  run->add_flag("--render", render,
                "write a picture per output, frame_NNNNN.png (the scene's render settings; needs a Vulkan device, "
                "also with --backend cpu)");

  std::string cmp_scene, cmp_ref, cmp_got;
  auto* compare = app.add_subcommand("compare",
                                     "hold one run's outputs against another's of the same scene "
                                     "(two backends): exit 0 if they agree, 5 if not");
  compare->add_option("scene", cmp_scene, "the scene both ran (its h bounds the bounding boxes' difference)")
      ->required()
      ->check(CLI::ExistingFile);
  compare->add_option("reference", cmp_ref, "output folder of the reference run (e.g. --backend cpu)")
      ->required()
      ->check(CLI::ExistingDirectory);
  compare->add_option("other", cmp_got, "output folder of the run to check")->required()->check(CLI::ExistingDirectory);

  std::string surf_scene, surf_ply, surf_out, surf_png;
  std::optional<bool> surf_aniso;
  std::optional<double> surf_centre_smoothing, surf_stretch;
  std::optional<std::uint32_t> surf_mesh_smoothing;
  auto* surface = app.add_subcommand(
      "surface", "the surface of a saved snapshot (a particles PLY of `run`): its components and volume");
  surface->add_option("scene", surf_scene, "the scene the snapshot belongs to (its surface settings)")
      ->required()
      ->check(CLI::ExistingFile);
  surface->add_option("particles", surf_ply, "a particles PLY that `run` wrote")->required()->check(CLI::ExistingFile);
  surface->add_option("--anisotropic", surf_aniso, "true / false: anisotropic kernels (default: the scene's)");
  surface->add_option("--centre-smoothing", surf_centre_smoothing, "the kernels' centre smoothing lambda in [0, 1]");
  surface->add_option("--max-stretch", surf_stretch, "the kernels' longest radius over the shortest, [1, 8]");
  surface->add_option("--mesh-smoothing", surf_mesh_smoothing, "iterations of Taubin smoothing of the mesh, [0, 50]");
  surface->add_option("--out", surf_out, "write the mesh: OBJ, or PLY for a .ply name");
  surface->add_option("--render", surf_png, "write a picture of it (PNG; the scene's render settings; Vulkan)");

  std::string plan_scene;
  auto* plan = app.add_subcommand("plan", "print the passes, shader variants and buffers a scene needs");
  plan->add_option("scene", plan_scene, "scene file (JSON)")->required();

  std::string stab_scene, stab_out, stab_backend = backend;
  std::vector<double> stab_ks, stab_factors, stab_etas, stab_cfls;
  std::optional<double> stab_time;
  std::uint64_t stab_max_steps = 2000;
  auto* stab = app.add_subcommand(
      "stability",
      "map stability over stiffness k x step factor (DFSPH: density tolerance x CFL factor): CSV, Markdown, PNG");
  stab->add_option("scene", stab_scene, "scene file (JSON)")->required();
  stab->add_option("--backend", stab_backend, "cpu, vulkan or d3d11 (those built in)")
      ->check(CLI::IsMember(fluid::backend_names()));
  stab->add_option("--k-values", stab_ks, "stiffness values, comma-separated (default 1,10,...,1e7)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  stab->add_option("--factors", stab_factors,
                   "step factors f, dt = f x the adaptive bound at t = 0 (default 0.1,0.25,0.5,1,1.5,2)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  stab->add_option("--density-errors", stab_etas,
                   "DFSPH: density tolerances eta, comma-separated (default 1e-4,5e-4,2e-3,1e-2)")
      ->delimiter(',')
      ->check(CLI::Range(1e-6, 0.1));
  stab->add_option("--cfl-values", stab_cfls, "DFSPH: CFL factors lambda, comma-separated (default 0.25,0.5,0.75,1)")
      ->delimiter(',')
      ->check(CLI::Range(0.001, 1.0));
  stab->add_option("--time", stab_time, "simulated seconds per run (default: min(time.duration, 0.1))")
      ->check(CLI::PositiveNumber);
  stab->add_option("--max-steps", stab_max_steps, "at most this many steps per run (default 2000)")
      ->check(CLI::PositiveNumber);
  stab->add_option("--out", stab_out, "output folder (default: out/<scene name>_stability)");
  stab->add_flag("--validation", validation, "Vulkan: enable the Khronos validation layer");
  stab->add_option("--device", device, "Vulkan: physical device index (default: the best)");

  // Error against run time: a sweep against a finer CPU reference (validation.h, README "Error against run time").
  std::string acc_scene, acc_out;
  fluid::AccuracyOptions acc;
  auto* accuracy = app.add_subcommand("accuracy",
                                      "error against wall and GPU time over a sweep, against a finer CPU "
                                      "reference: accuracy.csv, accuracy.md, accuracy.png");
  accuracy->add_option("scene", acc_scene, "scene file (JSON)")->required();
  accuracy->add_option("--backends", acc.backends, "backends to sweep (comma-separated; default cpu)")
      ->delimiter(',')
      ->check(CLI::IsMember(fluid::backend_names()));
  std::vector<std::string> acc_solvers;
  std::string acc_ref_solver;
  accuracy->add_option("--solvers", acc_solvers, "solvers to sweep (comma-separated wcsph,dfsph; default the scene's)")
      ->delimiter(',')
      ->check(CLI::IsMember({"wcsph", "dfsph"}));
  accuracy->add_option("--ref-solver", acc_ref_solver, "the reference's solver (default: the scene's)")
      ->check(CLI::IsMember({"wcsph", "dfsph"}));
  accuracy->add_option("--spacings", acc.spacings, "particle spacings, m (default: the scene's)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  accuracy->add_option("--dt-factors", acc.dt_factors, "fixed steps as multiples of the step bound (default 0.4,0.2)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  accuracy->add_option("--cell-ratios", acc.cell_ratios, "surface cell / spacing (default: the scene's)")
      ->delimiter(',')
      ->check(CLI::Range(0.25, 4.0));
  accuracy->add_option("--time", acc.time, "simulated seconds of every run (default 0.2)")->check(CLI::PositiveNumber);
  accuracy->add_option("--ref-spacing", acc.ref_spacing, "the reference's spacing (default: the smallest / 2)")
      ->check(CLI::PositiveNumber);
  accuracy->add_option("--ref-dt-factor", acc.ref_dt_factor, "the reference's dt factor (default: the smallest / 2)")
      ->check(CLI::PositiveNumber);
  accuracy->add_option("--ref-cell-ratio", acc.ref_cell_ratio, "the reference's cell ratio (default: the smallest)")
      ->check(CLI::Range(0.25, 4.0));
  accuracy->add_option("--out", acc_out, "output folder (default: out/<scene name>_accuracy)");
  accuracy->add_flag("--validation", acc.backend_options.validation, "Vulkan: enable the Khronos validation layer");

  // Physical validation scenes (scenes/validation/): a report against the analytic solution.
  std::string val_scene, val_out, val_kind;
  fluid::ValidationOptions val;
  auto* validate = app.add_subcommand("validate", "run a validation scene and write validation.md, .csv and .png");
  validate->add_option("scene", val_scene, "scene file (JSON), e.g. scenes/validation/hydrostatic.json")->required();
  validate->add_option("--kind", val_kind,
                       "hydrostatic, dam_break, still_tank or sloshing (default: from the scene's name)");
  validate->add_option("--backend", val.backend, "backend (default cpu)")->check(CLI::IsMember(fluid::backend_names()));
  validate->add_option("--time", val.time, "simulated seconds (default: the scene's time.duration)")
      ->check(CLI::PositiveNumber);
  validate->add_option("--out", val_out, "output folder (default: out/<scene name>_validation)");
  validate->add_option("--data", val.data_dir,
                       "folder of the published data to compare with (default: data/ beside the scene file)");
  validate->add_flag("--validation", val.backend_options.validation, "Vulkan: enable the Khronos validation layer");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints the message, or the help (0)
    return rc == 0 ? 0 : fluid::kExitUsage;
  }
  if (*accuracy) {
    acc.verbose = true;
    const auto solver = [](const std::string& n) { return n == "dfsph" ? fluid::Solver::Dfsph : fluid::Solver::Wcsph; };
    for (const auto& n : acc_solvers) acc.solvers.push_back(solver(n));
    if (!acc_ref_solver.empty()) acc.ref_solver = solver(acc_ref_solver);
    return fluid::accuracy_command(acc_scene, acc, acc_out);
  }
  if (*validate) return fluid::validate_command(val_scene, val_kind, val, val_out);
  if (*stab)
    return fluid::stability_command(stab_scene, stab_backend, stab_ks, stab_factors, stab_etas, stab_cfls, stab_time,
                                    stab_max_steps, stab_out, validation, device);
  if (*run)
    return fluid::run_command(scene, backend, steps, time, out, validation, device, render, warp, shader_dir,
                              resume_dir);
  if (*plan) return fluid::plan_command(plan_scene);
  if (*compare) return fluid::compare_command(cmp_scene, cmp_ref, cmp_got);
  if (*surface)
    return fluid::surface_command(surf_scene, surf_ply, surf_aniso, surf_centre_smoothing, surf_stretch,
                                  surf_mesh_smoothing, surf_out, surf_png);
  return 2;
}
