#include "run_scene.h"

#include "fluid/simulation.h"

#include <cstdio>

namespace fluid {

RunResult run_scene(const Scene& scene, const std::string& backend_name, const BackendOptions& bo, double time,
                    const std::function<void(const Snapshot&)>& at_output) {
  SimulationOptions so;
  so.backend = backend_name;
  so.backend_options = bo;
  so.surface = false;
  Simulation sim(scene, so);
  RunConfig config;
  config.time = time;
  if (at_output) {
    // The runner numbers its outputs; the time of output k is k x every (or the end).
    config.frame = [&](std::uint64_t, const Snapshot& snap, const SurfaceMesh*) { at_output(snap); };
  }
  RunResult r;
  r.summary = sim.run(config);
  r.last = sim.snapshot();
  return r;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace fluid
