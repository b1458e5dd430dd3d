// checkpoint.h - a simulation saved so that it continues exactly where it was: the backend's
// state, the clock, the emitters' progress and, for a whole run (run_simulation, fluidsim run),
// where its outputs stand. fluid::Simulation saves and loads them (simulation.h); a run writes
// one at every output (kCheckpointFile in its folder) and `fluidsim run SCENE --resume DIR`
// continues from it.
//
// What the next step reads, and so what is saved: the live particles in the backend's order
// (double positions and velocities and their ids: the grid pass ranks particles in this order)
// and their count. Every other buffer of the step is recomputed before it is read: the grid and
// the neighbour records from the positions, density and pressure by the density pass, the
// boundary pressure, the normals and the accelerations after them; grid_clear zeroes the step's
// maxima and the time-step pass sets dt from this step's maxima. The integrator is semi-implicit
// Euler and reads no earlier dt or acceleration. The last density pass's density and pressure of
// each particle are saved too, so that snapshot() after loading gives what it gave before saving.
//
// The file (little-endian whatever the host): "FLUIDCKP", u32 version, u64 payload bytes, u64
// FNV-1a 64 checksum of the payload, the payload. A file that is not one, of another version,
// truncated or with a wrong checksum is refused with a CheckpointError saying which.
#pragma once

#include "fluid/backend.h"
#include "fluid/outputs.h"
#include "fluid/plan.h"
#include "fluid/state.h"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace fluid {

inline constexpr const char* kCheckpointFile = "checkpoint.bin";  // in a run's output folder
inline constexpr std::uint32_t kCheckpointVersion = 3;

// A checkpoint that cannot be read, or does not belong to the simulation it is loaded into; the
// message names the file and what is wrong.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Checkpoint {
  // What it belongs to: a checkpoint is loaded only into a simulation of the same scene (the
  // same scene_fingerprint) with the same particle capacity.
  std::string scene_name;
  std::uint64_t scene_hash = 0;  // scene_fingerprint(plan)
  std::string backend;           // the backend that wrote it: "cpu", "vulkan", ...
  std::uint32_t capacity = 0;    // the plan's particle slots

  // The backend's state: the live particles in its order, and each array that the resource
  // table marks for the checkpoint (resources.def: the last density pass's density and pressure,
  // of particles[i]; DFSPH's warm starts, two a particle by its id), empty before the first step
  // (zero) and, for dfsph_warm, without DFSPH.
  std::vector<Particle> particles;
#define FLUID_CHECKPOINT_ARRAY_0(name)
#define FLUID_CHECKPOINT_ARRAY_1(name) std::vector<double> name;
#define FLUID_RESOURCE(id, name, slot, kind, format, element, count, part, host, checkpoint) \
  FLUID_CHECKPOINT_ARRAY_##checkpoint(name)
#include "fluid/resources.def"
#undef FLUID_CHECKPOINT_ARRAY_0
#undef FLUID_CHECKPOINT_ARRAY_1
  StepScalars step;  // step.n_active == particles.size()

  double time = 0.0;                   // simulated seconds
  std::uint64_t steps = 0;             // steps taken
  std::vector<std::uint64_t> emitted;  // EmitterSchedule::progress(): particles released per emitter

  // Where a whole run stands (run_simulation); absent (has_run false) for a Simulation saved by
  // hand between step() calls.
  bool has_run = false;
  std::uint64_t output_index = 0;  // the number (NNNNN) of the next output to write
  double next_output = 0.0;        // simulated time of the next scheduled output
  double dt = 0.0;                 // the last step's dt (stats.csv's column)
  // false when the run stopped here between scheduled outputs (--steps, --time): its last output
  // (number output_index, not in stats_rows) is written again when a resumed run ends here.
  bool last_was_output = true;
  double max_speed = 0.0;            // summary.json's figures so far: the fastest particle at any output
  std::uint64_t nan_count = 0;       // at the last output
  double wall_time = 0.0;            // s of stepping and outputs so far (a resumed run adds its own)
  std::vector<PassTiming> passes;    // the pass timings so far (summed with the resumed run's)
  std::vector<StatsRow> stats_rows;  // stats.csv's rows so far, one per output 0 .. output_index - 1
};

// Calls f(name, checkpoint's array, state's array, values a particle) for each array the
// checkpoint holds (C: Checkpoint or const Checkpoint; S: State or const State), in the table's
// order: a float's value a particle (density, pressure) or two (dfsph_warm's float2).
template <class C, class S, class F>
void for_each_checkpoint_array(C& c, S& s, F&& f) {
#define FLUID_CHECKPOINT_ARRAY_0(name, element)
#define FLUID_CHECKPOINT_ARRAY_1(name, element) f(#name, c.name, s.name, std::size_t{element} / 4);
#define FLUID_RESOURCE(id, name, slot, kind, format, element, count, part, host, checkpoint) \
  FLUID_CHECKPOINT_ARRAY_##checkpoint(name, element)
#include "fluid/resources.def"
#undef FLUID_CHECKPOINT_ARRAY_0
#undef FLUID_CHECKPOINT_ARRAY_1
}

// Writes `c` to `path` atomically (atomic_file.h): the file is the old checkpoint or the new one.
void write_checkpoint(const std::string& path, const Checkpoint& c);
// The file's bytes for a payload: the magic, the version, the payload's size and checksum, then
// the payload (write_checkpoint's framing; the fuzz target builds its inputs with it).
std::string checkpoint_frame(const std::string& payload);
// Reads a checkpoint; throws CheckpointError for a missing file, one that is not a checkpoint,
// another version, a truncated or corrupt one.
Checkpoint read_checkpoint(const std::string& path);

// A hash of everything in the plan's scene that decides the simulation and its outputs (the
// domain, the liquid, the blocks, the time and output settings, the boundaries, the emitters,
// the baked height map), not its render settings: equal for two loads of one scene file,
// different when a value that matters differs.
std::uint64_t scene_fingerprint(const Plan& plan);

// Throws CheckpointError unless `c` belongs to `plan`: the same scene (name and fingerprint) and
// capacity, n_active within it and the arrays' sizes consistent. `what` names the checkpoint.
void check_checkpoint(const Checkpoint& c, const Plan& plan, const std::string& what);

// The state to hand Backend::set_state: the particles, their count and scalars, and the
// densities and pressures padded to the plan's capacity (the other buffers left empty: zero).
State checkpoint_state(const Checkpoint& c, const Plan& plan);

}  // namespace fluid
