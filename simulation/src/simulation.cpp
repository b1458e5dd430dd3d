#include "fluid/simulation.h"

#include "fluid/policy.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>

#if defined(_WIN32)
#ifndef WIN32_LEAN_AND_MEAN
#define WIN32_LEAN_AND_MEAN
#endif
#ifndef NOMINMAX
#define NOMINMAX
#endif
#include <windows.h>
#endif

namespace fluid {

namespace {

constexpr std::uint64_t kCpuBytesPerParticle = 1050;  // measured (cpu_reference_bytes)
constexpr std::uint64_t kCpuBaseBytes = 64ull << 20;  // the program and its libraries, about
constexpr double kGiB = 1024.0 * 1024.0 * 1024.0;

// The backend's name is checked before the terrain is baked (which may take a device).
// The backend's name, then the scene as the JSON loader checks it (a scene built in C++ gets
// the same errors, naming the field, the value and what is allowed).
const Scene& checked(const Scene& scene, const SimulationOptions& options) {
  check_backend_name(options.backend);
  validate_scene(scene);
  if (options.backend == "cpu") {
    const std::uint64_t slots = options.capacity.value_or(static_cast<std::uint32_t>(scene.capacity()));
    const std::uint64_t need = cpu_reference_bytes(slots);
    const std::optional<std::uint64_t> have = options.host_memory ? options.host_memory : available_host_memory();
    if (have && need > *have) {
      char msg[512];
      std::snprintf(msg, sizeof msg,
                    "scene too large for this machine's memory: the CPU reference needs about %.2f GiB for %llu "
                    "particles (about %.0f B a particle), and %.2f GiB %s; raise fluid.spacing (twice the spacing, "
                    "an eighth of the particles) or run it on a GPU backend",
                    static_cast<double>(need) / kGiB, static_cast<unsigned long long>(slots),
                    static_cast<double>(need) / static_cast<double>(std::max<std::uint64_t>(slots, 1)),
                    static_cast<double>(*have) / kGiB,
                    options.host_memory ? "are allowed (SimulationOptions::host_memory)" : "are available");
      throw HostMemoryError(msg);
    }
  }
  return scene;
}

}  // namespace

std::uint64_t cpu_reference_bytes(std::uint64_t particles) {
  return particles * (kCpuBytesPerParticle + sizeof(Particle)) + kCpuBaseBytes;
}

std::optional<std::uint64_t> available_host_memory() {
#if defined(_WIN32)
  MEMORYSTATUSEX m{};
  m.dwLength = sizeof m;
  if (GlobalMemoryStatusEx(&m)) return static_cast<std::uint64_t>(m.ullAvailPhys);
  return std::nullopt;
#else
  std::ifstream in("/proc/meminfo");
  for (std::string line; std::getline(in, line);)  // "MemAvailable:   12345678 kB"
    if (line.rfind("MemAvailable:", 0) == 0) return std::stoull(line.substr(13)) * 1024u;
  return std::nullopt;
#endif
}

Simulation::Simulation(const Scene& scene, const SimulationOptions& options)
    : Simulation(scene, options, bake_terrain(checked(scene, options), options.backend_options)) {}

Plan Simulation::plan_for(const Scene& scene, const SimulationOptions& options, HeightField terrain) {
  check_backend_name(options.backend);
  return plan_for(scene, options, std::move(terrain), seed_particles(scene).size());
}

Plan Simulation::plan_for(const Scene& scene, const SimulationOptions& options, HeightField terrain,
                          std::size_t seeded) {
  const auto capacity = options.capacity.value_or(static_cast<std::uint32_t>(scene.capacity()));
  if (capacity > 0 && capacity < seeded)
    throw std::invalid_argument("capacity " + std::to_string(capacity) + " is below the scene's " +
                                std::to_string(seeded) + " seeded particles (allowed: at least " +
                                std::to_string(seeded) + ", or none for the scene's own)");
  PlanOptions po;
  po.surface = options.surface;
  return build_plan(scene, capacity, std::move(terrain), po);
}

Plan Simulation::plan_for(const Scene& scene, const SimulationOptions& options) {
  return plan_for(scene, options, bake_terrain(checked(scene, options), options.backend_options));
}

Simulation::Simulation(const Scene& scene, const SimulationOptions& options, HeightField terrain)
    : seeded_(seed_particles(checked(scene, options))),
      backend_(make_backend(options.backend, plan_for(scene, options, std::move(terrain), seeded_.size()),
                            options.backend_options)) {
  reset();
}

void Simulation::reset() {
  backend_->set_state(initial_state(seeded_));
  clock_.emplace(scene(), static_cast<std::uint32_t>(seeded_.size()));
  ran_ = false;
}

StepScalars Simulation::step() {
  if (ran_) throw std::logic_error("Simulation::step after run(): reset() first");
  return clock_->step(*backend_);
}

std::uint64_t Simulation::advance(double seconds, bool exact) {
  const double end = time() + seconds;
  // Exact: each step's dt capped at what is left, so the last one lands on `end` (on a GPU within
  // the float dt's rounding, hence the tolerance); then the cap is lifted again.
  const bool capping = exact && !scene().time.dt;
  const double tolerance = capping ? 1e-6 * kDtMax : 1e-9 * std::abs(end);
  bool capped = false;
  std::uint64_t n = 0;
  while (end - time() > tolerance || (n == 0 && seconds > 0.0)) {
    if (capping && end - time() < kDtMax) {
      backend_->set_dt_cap(std::max(end - time(), tolerance));
      capped = true;
    }
    step();
    ++n;
  }
  if (capped) backend_->set_dt_cap(kDtMax);
  return n;
}

RunSummary Simulation::run(const RunConfig& config) {
  reset();
  ran_ = true;
  return run_simulation(*backend_, *clock_, config);
}

Checkpoint Simulation::checkpoint() {
  if (ran_) throw std::logic_error("Simulation::checkpoint after run(): reset() first (the run's are in its out_dir)");
  Snapshot s = backend_->snapshot();
  Checkpoint c;
  c.scene_name = scene().name;
  c.scene_hash = scene_fingerprint(plan());
  c.backend = backend_->name();
  c.capacity = plan().n_particles;
  c.particles = std::move(s.particles);
  c.density = std::move(s.density);
  c.pressure = std::move(s.pressure);
  c.dfsph_warm = backend_->warm_starts();
  c.step = s.step;
  c.time = clock_->time();
  c.steps = clock_->steps();
  c.emitted = clock_->emitted();
  return c;
}

void Simulation::restore(const Checkpoint& c) { restore_from(c, "'" + c.scene_name + "'"); }

void Simulation::restore_from(const Checkpoint& c, const std::string& what) {
  if (ran_) throw std::logic_error("Simulation::load_checkpoint after run(): reset() first");
  check_checkpoint(c, plan(), what);
  Clock clock(scene(), static_cast<std::uint32_t>(seeded_.size()));
  try {
    clock.restore(c.time, c.steps, 0.0, c.emitted, c.particles.size());
  } catch (const std::invalid_argument& e) {
    throw CheckpointError("checkpoint " + what + ": " + e.what());
  }
  backend_->set_state(checkpoint_state(c, plan()));
  clock_.emplace(std::move(clock));
}

}  // namespace fluid
