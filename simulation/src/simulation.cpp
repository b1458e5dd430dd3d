#include "fluid/simulation.h"

#include "fluid/policy.h"

#include <stdexcept>
#include <utility>

namespace fluid {

namespace {

// The backend's name is checked before the terrain is baked (which may take a device).
// The backend's name, then the scene as the JSON loader checks it (a scene built in C++ gets
// the same errors, naming the field, the value and what is allowed).
const Scene& checked(const Scene& scene, const SimulationOptions& options) {
  check_backend_name(options.backend);
  validate_scene(scene);
  return scene;
}

}  // namespace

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

std::uint64_t Simulation::advance(double seconds) {
  const double end = time() + seconds;
  std::uint64_t n = 0;
  while (time() < end * (1.0 - 1e-9) || (n == 0 && seconds > 0.0)) {
    step();
    ++n;
  }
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
    clock.restore(c.time, c.steps, 0.0, c.emitted);
  } catch (const std::invalid_argument& e) {
    throw CheckpointError("checkpoint " + what + ": " + e.what());
  }
  backend_->set_state(checkpoint_state(c, plan()));
  clock_.emplace(std::move(clock));
}

}  // namespace fluid
