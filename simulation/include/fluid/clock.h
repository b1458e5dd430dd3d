// clock.h - the simulated clock, written once for Simulation::step and the whole run (runner.h):
// the emitters' particles due by now, the backend's step, then the time advanced by the scene's
// fixed time.dt or by the step's own dt.
#pragma once

#include "fluid/backend.h"
#include "fluid/emitters.h"
#include "fluid/scene.h"

#include <cstdint>
#include <optional>
#include <vector>

namespace fluid {

// Where one simulation of a scene stands: time, steps, the last step's dt and the emitters'
// progress (the backend holds the particles). A fixed time.dt advances the time to exactly
// steps x dt in double (the device holds dt as a float), so that every backend takes the same
// number of steps and outputs at the same ones.
class Clock {
 public:
  // At t = 0, nothing emitted yet; the emitters' particles take the ids from `seeded` on (the
  // free capacity after the seeded particles).
  Clock(const Scene& scene, std::uint32_t seeded);

  // The particles due by time() into the backend (at t = 0 those of the start).
  void emit_due(Backend& backend);
  // One step: emit_due, the backend's step, the time advanced. Returns the step's scalars.
  StepScalars step(Backend& backend);

  double time() const { return time_; }           // simulated seconds since the initial state
  std::uint64_t steps() const { return steps_; }  // steps since the initial state
  double dt() const { return dt_; }               // the last step's advance (0 before the first)
  std::vector<std::uint64_t> emitted() const { return emitters_.progress(); }

  // The clock as a checkpoint of `particles` live particles left it; std::invalid_argument for
  // emitters' progress that does not fit the scene or the particles (EmitterSchedule::restore),
  // the clock left as it was.
  void restore(double time, std::uint64_t steps, double dt, const std::vector<std::uint64_t>& emitted,
               std::uint64_t particles);

 private:
  std::optional<double> fixed_dt_;
  EmitterSchedule emitters_;
  double time_ = 0.0;
  double dt_ = 0.0;
  std::uint64_t steps_ = 0;
};

}  // namespace fluid
