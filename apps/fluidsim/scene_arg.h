// scene_arg.h - the scene file every fluidsim command reads, with the command line's
// `--set FIELD=VALUE` overrides (load_scene's, scene.h) applied.
#pragma once

#include "fluid/scene.h"

#include <string>
#include <vector>

namespace fluid {

// The --set overrides, in command-line order (main.cpp fills them before any command runs).
inline std::vector<std::string>& scene_sets() {
  static std::vector<std::string> sets;
  return sets;
}

inline Scene load_scene_arg(const std::string& path) { return load_scene(path, scene_sets()); }

}  // namespace fluid
