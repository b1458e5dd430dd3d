// scene_json.h - the JSON scene that the terrain and emitter tests (test_terrain.cpp,
// test_terrain_fields.cpp) change one field of, and parsing one.
#pragma once

#include "fluid/scene.h"

#include <nlohmann/json.hpp>

namespace fluid::test {

// A valid scene over [0, 1] x [-0.5, 1] x [0, 2] with one block; tests add a terrain or emitters.
inline nlohmann::json base_scene() {
  return nlohmann::json::parse(R"({
    "domain": {"min": [0, -0.5, 0], "max": [1, 1, 2]},
    "fluid": {"spacing": 0.05},
    "blocks": [{"min": [0, 0.5, 0], "max": [0.5, 1, 0.5]}],
    "time": {"duration": 2}
  })");
}

inline Scene parse(const nlohmann::json& j) { return fluid::parse_scene(j.dump(), "test.json"); }

}  // namespace fluid::test
