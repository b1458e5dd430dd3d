// run_scene.h - what the sweep and the validations share: a scene run for a while on a backend,
// with a callback at every output, and a number formatted for their reports.
#pragma once

#include "fluid/backends.h"
#include "fluid/runner.h"

#include <functional>
#include <string>

namespace fluid {

struct RunResult {
  RunSummary summary;
  Snapshot last;
};

// Runs the scene on a backend for `time` seconds (a Simulation without surface passes), calling
// `at_output` at every output.
RunResult run_scene(const Scene& scene, const std::string& backend_name, const BackendOptions& bo, double time,
                    const std::function<void(const Snapshot&)>& at_output = {});

// printf's format `f` of one number.
std::string fmt(const char* f, double v);

}  // namespace fluid
