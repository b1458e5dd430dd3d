// simulation.h - one simulation of a scene, set up as every app sets it up: the terrain baked,
// the plan built, a backend made by name and holding the scene's initial state. fluidsim (run,
// plan, validate, stability, accuracy), fluidbench and fluidview all start from here, so they
// run the same pipeline and see the same terrain whatever the backend.
//
//   Simulation sim(load_scene("scenes/dam_break.json"), {.backend = "vulkan"});
//   sim.advance(0.5);                      // step for 0.5 simulated seconds
//   const Snapshot s = sim.snapshot();     // particles, density, pressure
//   const SurfaceMesh mesh = sim.surface();
//   // or the whole run with its files, as `fluidsim run` writes them:
//   const RunSummary summary = sim.run({.out_dir = "out/dam_break"});
//   // saved and continued later, in this process or another:
//   sim.save_checkpoint("dam_break.ckpt");
//   Simulation later(load_scene("scenes/dam_break.json"), {.backend = "cpu"});
//   later.load_checkpoint("dam_break.ckpt");  // later.step() goes on as sim.step() would
#pragma once

#include "fluid/backend.h"
#include "fluid/backends.h"
#include "fluid/checkpoint.h"
#include "fluid/clock.h"
#include "fluid/emitters.h"
#include "fluid/outputs.h"
#include "fluid/plan.h"
#include "fluid/runner.h"
#include "fluid/scene.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace fluid {

struct SimulationOptions {
  std::string backend = "cpu";              // one of backend_names()
  BackendOptions backend_options{};         // validation layer, device index, WARP, shader_dir
  std::optional<std::uint32_t> capacity{};  // particle slots; default Scene::capacity() (seeded + emitters)
  // The surface passes and their buffers; default: when the scene writes surfaces (PlanOptions).
  std::optional<bool> surface{};
  // The host memory the CPU reference may take, bytes; default: what the machine has available
  // now (Linux: /proc/meminfo's MemAvailable; Windows: GlobalMemoryStatusEx). A "cpu" scene whose
  // estimate (cpu_reference_bytes) exceeds it is refused before anything is allocated.
  std::optional<std::uint64_t> host_memory{};
};

// The CPU reference's resident memory for `particles` particle slots, estimated: measured
// 1,050 B a slot (the 64,000- and 512,000-particle dam breaks of scenes/bench, 74 and 534 MB
// resident after one step; its doubles are five times the GPU's floats, with its neighbour
// lists), plus the seeded particles' list.
std::uint64_t cpu_reference_bytes(std::uint64_t particles);
// The machine's available memory (see SimulationOptions::host_memory), or nothing where it
// cannot be read.
std::optional<std::uint64_t> available_host_memory();

// Owns the backend (and through it the plan, the scene and the terrain's maps) and the
// emitters' schedule; neither copyable nor movable (the backend holds device memory).
//
// Costs: the constructor bakes the terrain (bake_terrain: the CPU height field, or a draw on a
// Vulkan device of its own for a mesh with "render": "gpu"), builds the plan (no device work),
// makes the backend (a device, pipelines and every buffer on a GPU backend) and uploads the
// seeded particles. step() is one step of the backend: on the GPU one submission, no readback
// but the step's scalars. snapshot() and surface() read back from the device (the surface runs
// the surface passes first); reset() uploads the initial state again.
//
// Errors, all from the constructor: std::invalid_argument "unknown backend 'NAME' (allowed: ...)"
// before anything else is done; then validate_scene's SceneError for a scene that the JSON
// loader would refuse (a field out of range, named with its value and what is allowed; no
// particles; a terrain above the domain), so that a scene built in C++ gets the same checks;
// std::invalid_argument for a capacity below the seeded particles; HostMemoryError for a "cpu"
// scene larger than the host memory (SimulationOptions::host_memory); bake_terrain's errors for a
// mesh with "render": "gpu" that cannot be rendered (no Vulkan device, or Vulkan left out of the
// build); the backend's own (NoVulkanDeviceError, DeviceCapacityError, NoD3D11DeviceError, ...).
class Simulation {
 public:
  explicit Simulation(const Scene& scene, const SimulationOptions& options = {});
  // With a height map baked already (bake_terrain(scene, ...)): for many simulations of variants
  // of one scene that share its terrain (fluidsim stability), or a map baked before the backend
  // is due (fluidview bakes it before it opens its window).
  Simulation(const Scene& scene, const SimulationOptions& options, HeightField terrain);
  // The plan such a simulation runs, terrain baked, without making its backend (nothing is
  // allocated on a device but a "gpu" terrain's bake): fluidsim plan. The constructors' errors
  // but the backend's.
  static Plan plan_for(const Scene& scene, const SimulationOptions& options = {});
  static Plan plan_for(const Scene& scene, const SimulationOptions& options, HeightField terrain);
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  const Scene& scene() const { return plan().scene; }
  const Plan& plan() const { return backend_->plan(); }
  const HeightField& terrain() const { return plan().terrain; }  // empty without a terrain
  // The scene's seeded particles (seed_particles), computed once: the initial state's.
  const std::vector<Particle>& seeded() const { return seeded_; }
  // The Backend interface, for the few callers that need it (per-pass timings, run_passes, the
  // geometry-shader route). Setting its state behind the Simulation's back leaves time() and
  // the emitters where they were.
  Backend& backend() { return *backend_; }

  // One step: first the emitters' particles due by time(), then the backend's step. Returns the
  // step's scalars; a fixed time.dt advances time() by exactly that (as run_simulation does).
  // No blow-up check (run() has one; find_blow_up on a snapshot). Throws std::logic_error
  // after run() until reset().
  StepScalars step();
  // Steps until time() has advanced by `seconds` (at least one step for seconds > 0); returns
  // the number of steps taken.
  // With `exact`, an adaptive step is shortened at the end (Backend::set_dt_cap) so that time()
  // ends on the start plus `seconds` (the CPU reference to the bit, a GPU within 5e-9 s); a fixed
  // time.dt ends on its first multiple at or past it, as without.
  std::uint64_t advance(double seconds, bool exact = false);
  double time() const { return clock_->time(); }           // simulated seconds since the initial state
  std::uint64_t steps() const { return clock_->steps(); }  // steps since the initial state

  // The particles with their density and pressure, read back (densities are those of the last
  // step: zero before the first).
  Snapshot snapshot() { return backend_->snapshot(); }
  // The liquid's surface as it is now (Backend::extract_surface; the plan needs its surface
  // passes on a GPU backend: options.surface or the scene's output.surface).
  SurfaceMesh surface() { return backend_->extract_surface(); }

  // Back to the initial state: the seeded particles, the emitters from the start, time 0.
  void reset();
  // The whole run from the initial state (reset() first), with its outputs,
  // as run_simulation does it (runner.h: stats.csv, PLY/OBJ/VTP snapshots, the .pvd indexes, a
  // checkpoint per output, summary.json, the blow-up check and its errors); with
  // config.resume, the run continued from the checkpoint in config.out_dir instead (runner.h).
  // Afterwards the state is the run's end; step() needs reset().
  RunSummary run(const RunConfig& config);

  // Checkpoints (checkpoint.h): everything step() needs to go on exactly as it would have, i.e.
  // the backend's live particles (in its order, double on the CPU; a GPU backend's are its
  // floats, exactly), their last densities and pressures, the step's scalars, time(), steps()
  // and the emitters' progress. save_checkpoint writes it atomically (the file is the old
  // checkpoint or the new one, whenever the process dies). The CPU reference continued from a
  // checkpoint takes bit for bit the steps it would have taken; a GPU backend's state is its
  // device's floats, restored exactly, and its steps are as reproducible as its runs are
  // (runs are bit-reproducible on one device). A checkpoint loads into a Simulation of the
  // same scene (scene_fingerprint: the same simulation settings, the same baked terrain) and
  // capacity on any backend (a CPU one on Vulkan: rounded to float). load_checkpoint throws
  // CheckpointError naming the file for a missing, truncated, corrupt or foreign checkpoint
  // and leaves the simulation as it was then. Both throw std::logic_error after run() until
  // reset() (a run keeps its own checkpoints in its folder: RunConfig::resume).
  Checkpoint checkpoint();
  void restore(const Checkpoint& checkpoint);
  void save_checkpoint(const std::string& path) { write_checkpoint(path, checkpoint()); }
  void load_checkpoint(const std::string& path) { restore_from(read_checkpoint(path), path); }

 private:
  static Plan plan_for(const Scene& scene, const SimulationOptions& options, HeightField terrain, std::size_t seeded);
  void restore_from(const Checkpoint& checkpoint, const std::string& what);
  std::vector<Particle> seeded_;
  std::unique_ptr<Backend> backend_;
  std::optional<Clock> clock_;  // time, steps and the emitters (clock.h), as run() leaves them too
  bool ran_ = false;            // run() has run since the last reset()
};

}  // namespace fluid
