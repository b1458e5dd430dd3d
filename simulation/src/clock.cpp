#include "fluid/clock.h"

namespace fluid {

Clock::Clock(const Scene& scene, std::uint32_t seeded) : fixed_dt_(scene.time.dt), emitters_(scene, seeded) {}

void Clock::emit_due(Backend& backend) { backend.emit(emitters_.due(time_)); }

StepScalars Clock::step(Backend& backend) {
  emit_due(backend);
  const StepScalars s = backend.step();
  ++steps_;
  dt_ = fixed_dt_ ? *fixed_dt_ : s.dt;
  time_ = fixed_dt_ ? static_cast<double>(steps_) * *fixed_dt_ : time_ + dt_;
  return s;
}

void Clock::restore(double time, std::uint64_t steps, double dt, const std::vector<std::uint64_t>& emitted,
                    std::uint64_t particles) {
  emitters_.restore(emitted, particles);  // (throws before it changes anything)
  time_ = time, steps_ = steps, dt_ = dt;
}

}  // namespace fluid
