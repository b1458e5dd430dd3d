// test_terrain_fields.cpp - the terrain's and the emitters' scene fields: every bad value rejected
// by name, emitters parsed and normalised, the capacity they add.
#include "fluid/scene.h"

#include "scene_json.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <string>

using fluid::Scene;
using fluid::test::base_scene;
using fluid::test::parse;
using Catch::Contains;
using json = nlohmann::json;
namespace fs = std::filesystem;

TEST_CASE("bad terrain fields are rejected by name", "[terrain][scene]") {
  json j = base_scene();
  j["terrain"] = json::parse(R"({"resolution": [8, 8], "shapes": [
      {"type": "plane", "height": 0}, {"type": "pit", "radius": 0.1, "depth": 0.1}]})");
  REQUIRE_NOTHROW(parse(j));
  const auto with = [&](const std::string& pointer, const json& value) {
    json k = j;
    k[json::json_pointer(pointer)] = value;
    return k;
  };
  REQUIRE_THROWS_WITH(parse(with("/terrain/shapes/0/radius", 0.1)),
                      Contains("terrain.shapes[0].radius") && Contains("unknown field") && Contains("type, height"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/shapes/1/type", "cone")),
                      Contains("terrain.shapes[1].type") && Contains("\"cone\"") && Contains("ridges"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/shapes/1/radius", 0)),
                      Contains("terrain.shapes[1].radius") && Contains("> 0"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/shapes/1/depth", -1)), Contains("terrain.shapes[1].depth"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/shapes/1/radius", "big")),
                      Contains("terrain.shapes[1].radius") && Contains("number"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/shapes/1", json{{"type", "pit"}, {"radius", 0.1}})),
                      Contains("terrain.shapes[1].depth") && Contains("missing"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/shapes/0", json{{"type", "slope"}, {"angle_deg", 90}})),
                      Contains("terrain.shapes[0].angle_deg") && Contains("[0, 89.9]"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/shapes/0", json{{"type", "ridges"}, {"wavelength", 0}, {"amplitude", 1}})),
                      Contains("terrain.shapes[0].wavelength"));
  REQUIRE_THROWS_WITH(
      parse(with("/terrain/shapes/0", json{{"type", "spikes"}, {"spacing", -1}, {"radius", 1}, {"height", 1}})),
      Contains("terrain.shapes[0].spacing"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/shapes/0", json{{"type", "step"}, {"height", 1}, {"direction", {0, 0}}})),
                      Contains("terrain.shapes[0].direction") && Contains("non-zero"));
  REQUIRE_THROWS_WITH(
      parse(with("/terrain/shapes/0", json{{"type", "noise"}, {"wavelength", 1}, {"amplitude", 1}, {"seed", -1}})),
      Contains("terrain.shapes[0].seed") && Contains("out of range"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/shapes", json::array())),
                      Contains("terrain.shapes") && Contains("non-empty"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/png", {{"path", "x.png"}})),
                      Contains("terrain") && Contains("'shapes' and 'png'") && Contains("exactly one"));
  REQUIRE_THROWS_WITH(parse(with("/terrain", {{"resolution", {8, 8}}})),
                      Contains("terrain") && Contains("exactly one"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/color", 1)), Contains("terrain.color") && Contains("unknown field"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/resolution", {0, 8})),
                      Contains("terrain.resolution[0]") && Contains("[1, 4096]"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/resolution", {8, 4097})), Contains("terrain.resolution[1]"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/resolution", {8.5, 8})),
                      Contains("terrain.resolution[0]") && Contains("integer"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/resolution", {8})), Contains("terrain.resolution") && Contains("[nx, nz]"));
  json k = j;
  k["terrain"].erase("resolution");
  REQUIRE_THROWS_WITH(parse(k), Contains("terrain.resolution") && Contains("missing"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/min", {-0.5, 0})), Contains("terrain.min") && Contains("outside"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/max", {1, 2.5})), Contains("terrain.max") && Contains("outside"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/max", {0.0, 1})), Contains("terrain") && Contains("must exceed"));
  REQUIRE_THROWS_WITH(parse(with("/terrain/min", {0, 0, 0})), Contains("terrain.min") && Contains("[x, z]"));

  json m = base_scene();
  m["terrain"] = {{"resolution", {8, 8}}, {"mesh", {{"path", "missing_mesh.obj"}}}};
  REQUIRE_THROWS_WITH(parse(m), Contains("terrain.mesh.path") && Contains("missing_mesh.obj") && Contains("not found"));
  m["terrain"]["mesh"]["path"] = fs::temp_directory_path().string();
  REQUIRE_THROWS_WITH(parse(m), Contains("terrain.mesh.path") && Contains("directory"));
  m["terrain"]["mesh"] = {{"path", "x.obj"}, {"scale", 1}, {"extra", 1}};
  REQUIRE_THROWS_WITH(parse(m), Contains("terrain.mesh.extra") && Contains("unknown field"));
  m["terrain"]["png"] = {{"path", "x.png"}};
  m["terrain"].erase("mesh");
  m["terrain"]["png"]["gamma"] = 2.2;
  REQUIRE_THROWS_WITH(parse(m), Contains("terrain.png.gamma") && Contains("unknown field"));
}

TEST_CASE("emitters parse, normalise their direction and default to the whole run", "[terrain][scene]") {
  json j = base_scene();
  j["emitters"] = json::parse(R"([
    {"position": [0.5, 0.9, 1], "direction": [0, -2, 0], "speed": 1.5, "radius": 0.05, "rate": 500, "start": 0.1, "stop": 0.6},
    {"position": [0, 0, 0], "direction": [1, 1, 0], "speed": 1, "radius": 0.025, "rate": 10}])");
  const Scene s = parse(j);
  REQUIRE(s.emitters.size() == 2);
  const fluid::Emitter& e = s.emitters[0];
  CHECK(e.position == glm::dvec3(0.5, 0.9, 1));
  CHECK(e.direction == glm::dvec3(0, -1, 0));
  CHECK(e.speed == 1.5);
  CHECK(e.radius == 0.05);
  CHECK(e.rate == 500);
  CHECK(e.start == 0.1);
  CHECK(e.stop == 0.6);
  CHECK(s.emitters[1].direction.x == Approx(std::sqrt(0.5)));
  CHECK(s.emitters[1].start == 0.0);
  CHECK(s.emitters[1].stop == fluid::Emitter{}.stop);  // the C++ default: until time.duration
  CHECK(std::isinf(s.emitters[1].stop));
}

TEST_CASE("a scene may leave out the fluid object for its defaults, and C++ starts from the same ones", "[scene]") {
  json j = base_scene();
  j.erase("fluid");
  const Scene s = parse(j);
  const Scene cpp;
  CHECK(s.fluid.spacing == cpp.fluid.spacing);
  CHECK(s.fluid.rest_density == cpp.fluid.rest_density);
  CHECK(s.fluid.viscosity == cpp.fluid.viscosity);
  CHECK(s.fluid.solver == cpp.fluid.solver);
  j["fluid"] = 3;
  REQUIRE_THROWS_WITH(parse(j), Contains("fluid") && Contains("expected an object"));
  j.erase("fluid");
  j.erase("time");
  REQUIRE_THROWS_WITH(parse(j), Contains("time") && Contains("missing"));
}

TEST_CASE("bad emitter values are rejected by name", "[terrain][scene]") {
  json j = base_scene();
  j["emitters"] = json::parse(R"([{"position": [0.5, 0.5, 0.5], "direction": [0, -1, 0], "speed": 1, "radius": 0.05,
                                   "rate": 100, "start": 0, "stop": 1}])");
  REQUIRE_NOTHROW(parse(j));
  const auto with = [&](const std::string& key, const json& value) {
    json k = j;
    k["emitters"][0][key] = value;
    return k;
  };
  REQUIRE_THROWS_WITH(parse(with("speed", 0)), Contains("emitters[0].speed") && Contains("> 0"));
  REQUIRE_THROWS_WITH(parse(with("radius", 0.02)), Contains("emitters[0].radius") && Contains("fluid.spacing / 2"));
  CHECK_NOTHROW(parse(with("radius", 0.025)));
  REQUIRE_THROWS_WITH(parse(with("rate", -5)), Contains("emitters[0].rate"));
  REQUIRE_THROWS_WITH(parse(with("start", -0.1)), Contains("emitters[0].start") && Contains(">= 0"));
  REQUIRE_THROWS_WITH(parse(with("stop", 0)), Contains("emitters[0].stop") && Contains("> start"));
  REQUIRE_THROWS_WITH(parse(with("direction", {0, 0, 0})), Contains("emitters[0].direction") && Contains("non-zero"));
  REQUIRE_THROWS_WITH(parse(with("position", {0.5, 1.5, 0.5})),
                      Contains("emitters[0].position") && Contains("outside the domain"));
  REQUIRE_THROWS_WITH(parse(with("position", {0.5, 0.5})), Contains("emitters[0].position") && Contains("3 numbers"));
  REQUIRE_THROWS_WITH(parse(with("colour", "blue")), Contains("emitters[0].colour") && Contains("unknown field"));
  json k = j;
  k["emitters"][0].erase("rate");
  REQUIRE_THROWS_WITH(parse(k), Contains("emitters[0].rate") && Contains("missing"));
  k = j;
  k["emitters"] = json::array({1});
  REQUIRE_THROWS_WITH(parse(k), Contains("emitters[0]") && Contains("expected an object"));
  k["emitters"] = 3;
  REQUIRE_THROWS_WITH(parse(k), Contains("emitters") && Contains("array"));
}

TEST_CASE("capacity counts seeded and emitted particles", "[terrain][scene]") {
  json j = base_scene();  // the block holds 10 x 10 x 10 particles
  CHECK(parse(j).capacity() == 1000);
  j["emitters"] = json::parse(R"([
    {"position": [0.5, 0.5, 0.5], "direction": [0, -1, 0], "speed": 1, "radius": 0.05, "rate": 100, "start": 0.5, "stop": 1.5},
    {"position": [0.5, 0.5, 0.5], "direction": [0, -1, 0], "speed": 1, "radius": 0.05, "rate": 10, "start": 1, "stop": 5},
    {"position": [0.5, 0.5, 0.5], "direction": [0, -1, 0], "speed": 1, "radius": 0.05, "rate": 3, "stop": 0.5}])");
  CHECK(parse(j).capacity() == 1000 + 100 + 10 + 2);  // stop clipped to time.duration; 1.5 rounds up

  j["emitters"][0]["rate"] = 1e8;  // 1e8 particles: over the limit
  REQUIRE_THROWS_WITH(parse(j), Contains("emitters") && Contains("emitters add") && Contains("16777216"));
}
