// test_scene.cpp - scene parsing: fields, defaults and every rejection naming its field.
#include "fluid/scene.h"

#include "temp_dir.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

using fluid::Scene;
using fluid::SceneError;
using fluid::PressureForce;
using fluid::Solver;
using fluid::load_scene;
namespace kernels = fluid::kernels;
using Catch::Contains;
using Catch::StartsWith;
using json = nlohmann::json;

namespace {

// A valid scene with every field given; tests change one thing at a time.
json full_scene() {
  return json::parse(R"({
    "name": "full",
    "description": "every field",
    "domain": {"min": [0, 0, 0], "max": [1, 0.5, 0.4]},
    "gravity": [0, -9.8, 0.5],
    "fluid": {"rest_density": 998, "stiffness": 2000, "viscosity": 0.05, "spacing": 0.02, "smoothing_ratio": 2.5,
              "clamp_negative_pressure": false, "pressure_force": "conservative"},
    "blocks": [{"min": [0, 0, 0], "max": [0.2, 0.2, 0.2]}, {"min": [0.5, 0, 0], "max": [0.6, 0.1, 0.1]}],
    "time": {"duration": 1.5, "dt": 2e-4},
    "collision": {"coefficient": 1.5},
    "output": {"every": 0.05, "particles": false}
  })");
}

json minimal_scene() {
  return json::parse(R"({
    "domain": {"min": [0, 0, 0], "max": [1, 1, 1]},
    "fluid": {"spacing": 0.05},
    "blocks": [{"min": [0, 0, 0], "max": [0.5, 0.5, 0.5]}],
    "time": {"duration": 2}
  })");
}

Scene parse(const json& j) { return fluid::parse_scene(j.dump(), "test.json"); }

using fluid::test::TempDir;

}  // namespace

TEST_CASE("a scene with every field parses", "[scene]") {
  const Scene s = parse(full_scene());
  CHECK(s.name == "full");
  CHECK(s.domain.min == glm::dvec3(0, 0, 0));
  CHECK(s.domain.max == glm::dvec3(1, 0.5, 0.4));
  CHECK(s.gravity == glm::dvec3(0, -9.8, 0.5));
  CHECK(s.fluid.rest_density == 998);
  CHECK(s.fluid.stiffness == 2000);
  CHECK(s.fluid.viscosity == 0.05);
  CHECK(s.fluid.spacing == 0.02);
  CHECK(s.fluid.smoothing_ratio == 2.5);
  CHECK_FALSE(s.fluid.clamp_negative_pressure);
  CHECK(s.fluid.pressure_force == PressureForce::Conservative);
  REQUIRE(s.blocks.size() == 2);
  CHECK(s.blocks[1].min == glm::dvec3(0.5, 0, 0));
  CHECK(s.blocks[1].max == glm::dvec3(0.6, 0.1, 0.1));
  CHECK(s.time.duration == 1.5);
  REQUIRE(s.time.dt.has_value());
  CHECK(*s.time.dt == 2e-4);
  CHECK(s.collision_coefficient == 1.5);
  CHECK(s.output.every == 0.05);
  CHECK_FALSE(s.output.particles);
  CHECK(s.h() == Approx(0.05));
  // Calibrated to the lattice (scene.h): m sum_lattice W = rho_0 with the density kernel; with the
  // cubic spline within 0.2% of the true mass rho_0 spacing^3 (at h = 2.5 spacings), with poly6
  // within 6%; the surface's volume is poly6's.
  double cubic = 0.0, poly6 = 0.0;
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j)
      for (int k = -3; k <= 3; ++k) {
        const double r2 = 0.02 * 0.02 * (i * i + j * j + k * k);
        cubic += kernels::cubic(std::sqrt(r2), 0.05);
        poly6 += kernels::poly6(r2, 0.05);
      }
  REQUIRE(s.density_kernel() == kernels::DensityKernel::Cubic);
  CHECK(s.particle_mass() * cubic == Approx(998.0).epsilon(1e-12));
  CHECK(s.particle_mass() == Approx(998 * 0.02 * 0.02 * 0.02).epsilon(0.002));
  CHECK(s.particle_volume() * poly6 == Approx(1.0).epsilon(1e-12));
  CHECK(s.particle_volume() == Approx(0.02 * 0.02 * 0.02).epsilon(0.06));
  Scene paper = s;
  paper.fluid.pressure_force = PressureForce::Paper;
  CHECK(paper.particle_mass() == Approx(998.0 * s.particle_volume()).epsilon(1e-12));
}

TEST_CASE("optional fields take their defaults", "[scene]") {
  const Scene s = parse(minimal_scene());
  const fluid::FluidParams f;
  CHECK(s.name == "test.json");
  CHECK(s.gravity == glm::dvec3(0, -9.81, 0));
  CHECK(s.fluid.rest_density == f.rest_density);
  CHECK(s.fluid.stiffness == f.stiffness);
  CHECK(s.fluid.viscosity == f.viscosity);
  CHECK(s.fluid.smoothing_ratio == f.smoothing_ratio);
  CHECK(s.fluid.clamp_negative_pressure == f.clamp_negative_pressure);
  CHECK(s.fluid.pressure_force == PressureForce::Conservative);
  CHECK(s.density_kernel() == kernels::DensityKernel::Cubic);
  CHECK(s.fluid.spacing == 0.05);
  CHECK_FALSE(s.time.dt.has_value());
  CHECK(s.time.cfl == 0.4);
  CHECK(s.time.duration == 2);
  CHECK(s.collision_coefficient == 1.0);
  CHECK(s.output.every == 0.02);
  CHECK(s.output.particles);

  json j = minimal_scene();
  j["time"]["cfl"] = 0.25;
  const Scene a = parse(j);
  CHECK_FALSE(a.time.dt.has_value());
  CHECK(a.time.cfl == 0.25);
  CHECK(fluid::parse_scene(minimal_scene().dump()).name == "scene");
}

TEST_CASE("load_scene reads the dam break scene", "[scene]") {
  const std::string path = FLUID_SOURCE_DIR "/scenes/dam_break.json";
  const Scene s = fluid::load_scene(path);
  CHECK(s.name == "dam_break");
  CHECK_FALSE(s.blocks.empty());
  CHECK(s.fluid.spacing > 0);
  CHECK_NOTHROW(fluid::validate_scene(s));
}

TEST_CASE("every bundled scene loads and validates, the GPU variants too", "[scene]") {
  std::size_t n = 0, gpu = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(FLUID_SOURCE_DIR "/scenes")) {
    if (e.path().extension() != ".json") continue;
    INFO(e.path().string());
    Scene s;
    REQUIRE_NOTHROW(s = fluid::load_scene(e.path().string()));
    CHECK_NOTHROW(fluid::validate_scene(s));
    CHECK(s.name == e.path().stem().string());
    ++n;
    gpu += e.path().parent_path().filename() == "gpu";
  }
  CHECK(n >= 10);
  CHECK(gpu >= 2);  // the showcase scenes' finer variants for a real GPU
}

TEST_CASE("load_scene names the scene after the file and errors after the path", "[scene]") {
  TempDir dir;
  const std::string path = (dir.path / "my_scene.json").string();
  { std::ofstream(path) << minimal_scene().dump(2); }
  CHECK(fluid::load_scene(path).name == "my_scene");

  json j = minimal_scene();
  j["fluid"]["spacing"] = -1;
  { std::ofstream(path) << j.dump(2); }
  REQUIRE_THROWS_WITH(fluid::load_scene(path), StartsWith(path) && Contains("fluid.spacing"));
}

TEST_CASE("a missing scene file names the path and the reason", "[scene]") {
  TempDir dir;
  const std::string path = (dir.path / "nope.json").string();
  REQUIRE_THROWS_AS(fluid::load_scene(path), SceneError);
  REQUIRE_THROWS_WITH(fluid::load_scene(path), Contains(path) && Contains("No such file"));
  REQUIRE_THROWS_WITH(fluid::load_scene(dir.path.string()), Contains(dir.path.string()) && Contains("directory"));
}

TEST_CASE("malformed JSON reports the position", "[scene]") {
  const std::string text =
      "{\n  \"domain\": {\"min\": [0, 0, 0], \"max\": [1, 1, 1]},\n  \"fluid\": {\"spacing\": 0.05,}\n}";
  REQUIRE_THROWS_AS(fluid::parse_scene(text, "bad.json"), SceneError);
  REQUIRE_THROWS_WITH(fluid::parse_scene(text, "bad.json"), StartsWith("bad.json") && Contains("line 3"));
  REQUIRE_THROWS_WITH(fluid::parse_scene("", "empty.json"), StartsWith("empty.json") && Contains("JSON"));
  REQUIRE_THROWS_WITH(fluid::parse_scene("[1, 2]", "arr.json"), Contains("expected an object"));
}

TEST_CASE("a field given twice is rejected", "[scene]") {
  const std::string text = R"({"domain": {"min": [0,0,0], "max": [1,1,1]}, "fluid": {"spacing": 0.05, "spacing": 0.1},
    "blocks": [{"min": [0,0,0], "max": [0.5,0.5,0.5]}], "time": {"duration": 1}})";
  REQUIRE_THROWS_WITH(fluid::parse_scene(text, "dup.json"), Contains("fluid.spacing") && Contains("twice"));
  const std::string nested = R"({"domain": {"min": [0,0,0], "max": [1,1,1]}, "fluid": {"spacing": 0.05},
    "blocks": [{"min": [0,0,0], "max": [0.5,0.5,0.5]}, {"min": [0.6,0,0], "max": [0.9,0.5,0.5], "min": [0,0,0]}],
    "time": {"duration": 1}})";
  REQUIRE_THROWS_WITH(fluid::parse_scene(nested, "dup.json"), Contains("blocks[1].min") && Contains("twice"));
}

TEST_CASE("unknown fields are rejected with the allowed ones listed", "[scene]") {
  json j = full_scene();
  j["colour"] = "blue";
  REQUIRE_THROWS_WITH(parse(j), StartsWith("test.json") && Contains("colour") && Contains("unknown") &&
                                    Contains("domain") && Contains("blocks"));

  j = full_scene();
  j["fluid"]["spaceing"] = 0.02;
  REQUIRE_THROWS_WITH(parse(j), Contains("fluid.spaceing") && Contains("spacing") && Contains("smoothing_ratio"));

  j = full_scene();
  j["blocks"][1]["centre"] = {0, 0, 0};
  REQUIRE_THROWS_WITH(parse(j), Contains("blocks[1].centre"));

  j = full_scene();
  j["output"]["format"] = "vtk";
  REQUIRE_THROWS_WITH(parse(j), Contains("output.format"));
}

TEST_CASE("a scene's fields are overridden by FIELD=VALUE (fluidsim --set), checked as the file's", "[scene]") {
  const std::string path = FLUID_SOURCE_DIR "/scenes/dam_break.json";
  const Scene base = load_scene(path);
  const Scene s = load_scene(path, {"fluid.spacing=0.04", "fluid.solver=dfsph", "blocks.0.max=[0.2, 0.4, 0.5]",
                                    "surface.anisotropic=true", "name=\"dam_break_coarse\""});
  CHECK(s.fluid.spacing == 0.04);
  CHECK(s.fluid.solver == Solver::Dfsph);  // a bare word is a string
  CHECK(s.blocks.at(0).max == glm::dvec3(0.2, 0.4, 0.5));
  CHECK(s.surface.anisotropic);
  CHECK(s.name == "dam_break_coarse");
  CHECK(s.fluid.viscosity == base.fluid.viscosity);                              // the rest as the file says
  CHECK(load_scene(path, {"render.camera.fov_deg=30"}).render.fov_deg == 30.0);  // objects made on the way
  // A bad value gets the field's own error; a malformed override or path its own.
  REQUIRE_THROWS_WITH(load_scene(path, {"fluid.spacing=-1"}), Contains("fluid.spacing") && Contains("> 0"));
  REQUIRE_THROWS_WITH(load_scene(path, {"fluid.spacin=1"}), Contains("fluid.spacin") && Contains("unknown field"));
  REQUIRE_THROWS_WITH(load_scene(path, {"fluid.spacing"}), Contains("expected FIELD=VALUE"));
  REQUIRE_THROWS_WITH(load_scene(path, {"blocks.2.min=[0,0,0]"}), Contains("blocks has 1 entries"));
  REQUIRE_THROWS_WITH(load_scene(path, {"fluid.spacing.x=1"}), Contains("fluid.spacing is number, not an object"));
}

TEST_CASE("missing required fields are named", "[scene]") {
  // (The fluid object is optional: every field in it has a default; test_terrain_fields.cpp.)
  for (const char* key : {"domain", "blocks", "time"}) {
    json j = full_scene();
    j.erase(key);
    REQUIRE_THROWS_WITH(parse(j), Contains(key) && Contains("missing"));
  }
  // Blocks are optional when emitters supply the liquid.
  json e = full_scene();
  e.erase("blocks");
  e["emitters"] = json::parse(R"([{"position": [0.5, 0.4, 0.2], "direction": [0, -1, 0], "speed": 1, "radius": 0.04,
                                   "rate": 500}])");
  CHECK(parse(e).blocks.empty());
  json j = full_scene();
  j["time"].erase("duration");
  REQUIRE_THROWS_WITH(parse(j), Contains("time.duration") && Contains("missing"));
  j = full_scene();
  j["domain"].erase("max");
  REQUIRE_THROWS_WITH(parse(j), Contains("domain.max"));
}

TEST_CASE("spacing must be positive", "[scene]") {
  for (double v : {-0.02, 0.0}) {
    json j = full_scene();
    j["fluid"]["spacing"] = v;
    REQUIRE_THROWS_AS(parse(j), SceneError);
    REQUIRE_THROWS_WITH(parse(j), StartsWith("test.json") && Contains("fluid.spacing") && Contains("> 0"));
  }
  json j = full_scene();
  j["fluid"]["spacing"] = -0.02;
  REQUIRE_THROWS_WITH(parse(j), Contains("-0.02"));
}

TEST_CASE("rest density must be positive", "[scene]") {
  for (double v : {-1000.0, 0.0}) {
    json j = full_scene();
    j["fluid"]["rest_density"] = v;
    REQUIRE_THROWS_WITH(parse(j), Contains("fluid.rest_density") && Contains("> 0"));
  }
}

TEST_CASE("other fluid parameters are range-checked", "[scene]") {
  json j = full_scene();
  j["fluid"]["stiffness"] = 0;
  REQUIRE_THROWS_WITH(parse(j), Contains("fluid.stiffness"));
  j["fluid"]["stiffness"] = 1e10;
  REQUIRE_THROWS_WITH(parse(j), Contains("fluid.stiffness") && Contains("1e+09"));
  j = full_scene();
  j["fluid"]["viscosity"] = -0.1;
  REQUIRE_THROWS_WITH(parse(j), Contains("fluid.viscosity") && Contains(">= 0"));
  j["fluid"]["viscosity"] = 0;
  CHECK_NOTHROW(parse(j));
  for (double v : {0.5, 4.5}) {
    j = full_scene();
    j["fluid"]["smoothing_ratio"] = v;
    REQUIRE_THROWS_WITH(parse(j), Contains("fluid.smoothing_ratio") && Contains("[1, 4]"));
  }
}

TEST_CASE("duration, dt and cfl are range-checked", "[scene]") {
  for (double v : {0.0, -1.0}) {
    json j = full_scene();
    j["time"]["duration"] = v;
    REQUIRE_THROWS_WITH(parse(j), Contains("time.duration") && Contains("> 0"));
  }
  json j = full_scene();
  j["time"]["dt"] = 0;
  REQUIRE_THROWS_WITH(parse(j), Contains("time.dt"));
  j = minimal_scene();
  for (double v : {0.0, 1.5}) {
    j["time"]["cfl"] = v;
    REQUIRE_THROWS_WITH(parse(j), Contains("time.cfl") && Contains("[0.001, 1]"));
  }
  j = full_scene();
  j["output"]["every"] = 0;
  REQUIRE_THROWS_WITH(parse(j), Contains("output.every"));
}

TEST_CASE("dt and cfl are mutually exclusive", "[scene]") {
  json j = full_scene();
  j["time"]["cfl"] = 0.4;
  REQUIRE_THROWS_WITH(parse(j), Contains("time.dt") && Contains("time.cfl") && Contains("exclusive"));
}

TEST_CASE("collision coefficient must lie in [1, 2]", "[scene]") {
  for (double v : {0.5, 2.5}) {
    json j = full_scene();
    j["collision"]["coefficient"] = v;
    REQUIRE_THROWS_WITH(parse(j), Contains("collision.coefficient") && Contains("[1, 2]"));
  }
  for (double v : {1.0, 2.0}) {
    json j = full_scene();
    j["collision"]["coefficient"] = v;
    CHECK(parse(j).collision_coefficient == v);
  }
}

TEST_CASE("the domain must have positive extent", "[scene]") {
  json j = full_scene();
  j["domain"]["max"] = {1, 0, 0.4};
  REQUIRE_THROWS_WITH(parse(j), Contains("domain") && Contains("on y"));
}

TEST_CASE("blocks must lie inside the domain", "[scene]") {
  json j = full_scene();
  j["blocks"][1]["max"] = {1.2, 0.1, 0.1};
  REQUIRE_THROWS_WITH(parse(j), Contains("blocks[1]") && Contains("outside the domain"));

  // Exactly on the boundary is allowed.
  j = full_scene();
  j["blocks"][1] = {{"min", {0.8, 0.3, 0.2}}, {"max", {1, 0.5, 0.4}}};
  CHECK_NOTHROW(parse(j));
}

TEST_CASE("blocks must not overlap", "[scene]") {
  json j = full_scene();
  j["blocks"][1]["min"] = {0.1, 0.05, 0.05};
  REQUIRE_THROWS_WITH(parse(j), Contains("blocks[0]") && Contains("blocks[1]") && Contains("overlap"));

  // Touching faces are allowed.
  j = full_scene();
  j["blocks"][1] = {{"min", {0.2, 0, 0}}, {"max", {0.4, 0.2, 0.2}}};
  CHECK_NOTHROW(parse(j));
}

TEST_CASE("a scene without particles is rejected", "[scene]") {
  json j = full_scene();
  j["blocks"] = json::array();
  REQUIRE_THROWS_WITH(parse(j), Contains("blocks") && Contains("no particles"));

  j = full_scene();
  j["blocks"][1]["max"] = {0.6, 0.01, 0.1};  // 0.01 thick, spacing 0.02
  REQUIRE_THROWS_WITH(parse(j), Contains("blocks[1]") && Contains("no particles") && Contains("fluid.spacing"));

  j = full_scene();
  j["blocks"][1]["max"] = {0.6, 0.0, 0.1};
  REQUIRE_THROWS_WITH(parse(j), Contains("blocks[1]"));

  // A block exactly one spacing thick holds one layer.
  j = full_scene();
  j["blocks"][1]["max"] = {0.6, 0.02, 0.1};
  CHECK_NOTHROW(parse(j));
}

TEST_CASE("particle and cell counts are bounded", "[scene]") {
  json j = minimal_scene();
  j["fluid"]["spacing"] = 1e-3;  // 500^3 particles
  REQUIRE_THROWS_WITH(parse(j), Contains("blocks") && Contains("particles") && Contains("fluid.spacing"));

  j = minimal_scene();
  j["domain"]["max"] = {1e6, 1e6, 1e6};  // (1e6 / 0.1)^3 cells: would overflow 32 bits
  REQUIRE_THROWS_WITH(parse(j), Contains("domain") && Contains("cells") && Contains("fluid.smoothing_ratio"));
}

TEST_CASE("wrong types are rejected", "[scene]") {
  json j = full_scene();
  j["fluid"]["spacing"] = "0.02";
  REQUIRE_THROWS_WITH(parse(j), Contains("fluid.spacing") && Contains("expected a number") && Contains("string"));

  j = full_scene();
  j["fluid"] = 3;
  REQUIRE_THROWS_WITH(parse(j), Contains("fluid") && Contains("expected an object"));

  j = full_scene();
  j["blocks"] = {{"min", {0, 0, 0}}};
  REQUIRE_THROWS_WITH(parse(j), Contains("blocks") && Contains("expected an array"));

  j = full_scene();
  j["output"]["particles"] = 1;
  REQUIRE_THROWS_WITH(parse(j), Contains("output.particles") && Contains("true or false"));

  j = full_scene();
  j["fluid"]["clamp_negative_pressure"] = "no";
  REQUIRE_THROWS_WITH(parse(j), Contains("fluid.clamp_negative_pressure") && Contains("true or false"));

  j = full_scene();
  j["fluid"]["pressure_force"] = "paper";
  CHECK(parse(j).fluid.pressure_force == PressureForce::Paper);
  CHECK(parse(j).density_kernel() == kernels::DensityKernel::Poly6);
  for (const json& bad : {json("Paper"), json(1), json("monaghan")}) {
    j["fluid"]["pressure_force"] = bad;
    REQUIRE_THROWS_WITH(parse(j), Contains("fluid.pressure_force") && Contains("\"conservative\" or \"paper\""));
  }

  j = full_scene();
  j["domain"]["min"][1] = nullptr;
  REQUIRE_THROWS_WITH(parse(j), Contains("domain.min[1]") && Contains("null"));

  j = full_scene();
  j["name"] = 7;
  REQUIRE_THROWS_WITH(parse(j), Contains("name") && Contains("string"));
}

TEST_CASE("vectors must have three components", "[scene]") {
  json j = full_scene();
  j["gravity"] = {0, -9.81};
  REQUIRE_THROWS_WITH(parse(j), Contains("gravity") && Contains("3 numbers") && Contains("2 elements"));

  j = full_scene();
  j["blocks"][0]["min"] = {0, 0, 0, 0};
  REQUIRE_THROWS_WITH(parse(j), Contains("blocks[0].min") && Contains("3 numbers"));
}

TEST_CASE("non-finite numbers are rejected", "[scene]") {
  const std::string text = R"({"domain": {"min": [0,0,0], "max": [1,1,1]}, "fluid": {"spacing": 0.05},
    "blocks": [{"min": [0,0,0], "max": [0.5,0.5,0.5]}], "time": {"duration": 1e999}})";
  REQUIRE_THROWS_WITH(fluid::parse_scene(text, "inf.json"), StartsWith("inf.json") && Contains("1e999"));
}

TEST_CASE("validate_scene checks scenes built in code", "[scene]") {
  Scene s;
  s.name = "code";
  s.domain = {glm::dvec3(0), glm::dvec3(1)};
  s.blocks = {{glm::dvec3(0), glm::dvec3(0.5)}};
  CHECK_NOTHROW(fluid::validate_scene(s));
  s.collision_coefficient = 2.5;
  REQUIRE_THROWS_WITH(fluid::validate_scene(s), StartsWith("code") && Contains("collision.coefficient"));
  s.collision_coefficient = 1.0;
  s.fluid.spacing = std::nan("");
  REQUIRE_THROWS_WITH(fluid::validate_scene(s), Contains("fluid.spacing") && Contains("finite"));
}

TEST_CASE("surface output and its cell ratio", "[scene]") {
  const Scene d = parse(minimal_scene());
  CHECK_FALSE(d.output.surface);
  CHECK(d.surface.cell_ratio == 0.7);
  json j = full_scene();
  j["output"]["surface"] = true;
  j["surface"] = json::parse(R"({"cell_ratio": 1.0})");
  const Scene s = parse(j);
  CHECK(s.output.surface);
  CHECK(s.surface.cell_ratio == 1.0);
  j["surface"]["cell_ratio"] = 0.1;
  REQUIRE_THROWS_WITH(parse(j), Contains("surface.cell_ratio") && Contains("[0.25, 4]"));
  j["surface"] = json::parse(R"({"iso": 0.5})");
  REQUIRE_THROWS_WITH(parse(j), Contains("surface") && Contains("iso"));
}

TEST_CASE("surface: round kernels by default; the anisotropic kernels' settings and their ranges", "[scene]") {
  const Scene d = parse(minimal_scene());
  CHECK_FALSE(d.surface.anisotropic);
  CHECK(d.surface.max_stretch == 4.0);
  CHECK(d.surface.centre_smoothing == 0.15);
  json j = full_scene();
  j["surface"] = json::parse(R"({"anisotropic": true, "max_stretch": 3, "centre_smoothing": 0.5})");
  const Scene s = parse(j);
  CHECK(s.surface.anisotropic);
  CHECK(s.surface.max_stretch == 3.0);
  CHECK(s.surface.centre_smoothing == 0.5);
  j["surface"]["max_stretch"] = 0.5;
  REQUIRE_THROWS_WITH(parse(j), Contains("surface.max_stretch") && Contains("[1, 8]"));
  j["surface"]["max_stretch"] = 4;
  j["surface"]["centre_smoothing"] = 1.5;
  REQUIRE_THROWS_WITH(parse(j), Contains("surface.centre_smoothing") && Contains("[0, 1]"));
  j["surface"]["centre_smoothing"] = 0.1;
  j["surface"]["anisotropic"] = "yes";
  REQUIRE_THROWS_WITH(parse(j), Contains("surface.anisotropic"));
  j["surface"]["anisotropic"] = false;
  CHECK(d.surface.mesh_smoothing == 0);
  j["surface"]["mesh_smoothing"] = 30;
  CHECK(parse(j).surface.mesh_smoothing == 30);
  for (double bad : {-1.0, 2.5, 51.0}) {
    j["surface"]["mesh_smoothing"] = bad;
    REQUIRE_THROWS_WITH(parse(j), Contains("surface.mesh_smoothing") && Contains("[0, 50]"));
  }
}

TEST_CASE("boundary: particles on and free-slip by default, friction >= 0", "[scene]") {
  const Scene d = parse(minimal_scene());
  CHECK(d.boundary.particles);
  CHECK(d.boundary.viscosity == 0.0);
  json j = full_scene();
  j["boundary"] = json::parse(R"({"particles": false, "viscosity": 0.5})");
  const Scene s = parse(j);
  CHECK_FALSE(s.boundary.particles);
  CHECK(s.boundary.viscosity == 0.5);
  j["boundary"]["particles"] = 1;
  REQUIRE_THROWS_WITH(parse(j), Contains("boundary.particles"));
  j["boundary"] = json::parse(R"({"viscosity": -1})");
  REQUIRE_THROWS_WITH(parse(j), Contains("boundary.viscosity") && Contains(">= 0"));
  j["boundary"] = json::parse(R"({"friction": 1})");
  REQUIRE_THROWS_WITH(parse(j), Contains("boundary") && Contains("friction"));
  // The old switch names its replacement.
  j = full_scene();
  j["collision"]["wall_pressure"] = false;
  REQUIRE_THROWS_WITH(parse(j), Contains("collision.wall_pressure") && Contains("boundary.particles"));
}

TEST_CASE("fluid.artificial_viscosity: 0.02 by default, [0, 1]", "[scene]") {
  CHECK(parse(minimal_scene()).fluid.artificial_viscosity == 0.02);
  json j = full_scene();
  j["fluid"]["artificial_viscosity"] = 0.0;
  CHECK(parse(j).fluid.artificial_viscosity == 0.0);
  for (double bad : {-0.01, 1.5}) {
    j["fluid"]["artificial_viscosity"] = bad;
    REQUIRE_THROWS_WITH(parse(j), Contains("fluid.artificial_viscosity") && Contains("[0, 1]"));
  }
  j["fluid"]["artificial_viscosity"] = "high";
  REQUIRE_THROWS_WITH(parse(j), Contains("fluid.artificial_viscosity"));
}

TEST_CASE("a scene name must be a plain folder name", "[scene]") {
  for (const char* bad : {"../escape", "a/b", "a\\b", "..", "."}) {
    json j = full_scene();
    j["name"] = bad;
    REQUIRE_THROWS_WITH(parse(j), Contains("name") && Contains("plain folder name"));
  }
  json j = full_scene();
  j["name"] = "road spill 2";
  CHECK(parse(j).name == "road spill 2");
}

TEST_CASE("output.every and time.dt cannot ask for endless work", "[scene]") {
  json j = full_scene();
  j["output"]["every"] = 1e-21;
  REQUIRE_THROWS_WITH(parse(j), Contains("output.every") && Contains("million outputs"));
  j = full_scene();
  j["time"]["dt"] = 1e-15;
  REQUIRE_THROWS_WITH(parse(j), Contains("time.dt") && Contains("billion steps"));
}

TEST_CASE("render: sizes, camera and toggles, with their defaults", "[scene][render]") {
  const Scene d = parse(minimal_scene());
  CHECK(d.render.width == 960);
  CHECK(d.render.height == 540);
  CHECK_FALSE(d.render.camera_position.has_value());
  CHECK_FALSE(d.render.camera_target.has_value());
  CHECK(d.render.fov_deg == 45.0);
  CHECK_FALSE(d.render.particles);
  CHECK(d.render.surface);
  CHECK(d.render.terrain);

  json j = full_scene();
  j["render"] = json::parse(R"({"width": 320, "height": 200, "particles": true, "surface": false, "terrain": false,
                                "camera": {"position": [2, 1, 3], "target": [0.5, 0.2, 0.2], "fov_deg": 60}})");
  const Scene s = parse(j);
  CHECK(s.render.width == 320);
  CHECK(s.render.height == 200);
  CHECK(s.render.camera_position == glm::dvec3(2, 1, 3));
  CHECK(s.render.camera_target == glm::dvec3(0.5, 0.2, 0.2));
  CHECK(s.render.fov_deg == 60.0);
  CHECK(s.render.particles);
  CHECK_FALSE(s.render.surface);
  CHECK_FALSE(s.render.terrain);

  j["render"] = json::parse(R"({"camera": {"fov_deg": 30}})");  // the default view, narrower
  CHECK(parse(j).render.fov_deg == 30.0);
  CHECK_FALSE(parse(j).render.camera_position.has_value());
}

TEST_CASE("render: bad fields are rejected naming them", "[scene][render]") {
  const auto rejects = [](const char* render, const std::string& field, const std::string& what) {
    json j = full_scene();
    j["render"] = json::parse(render);
    INFO(render);
    REQUIRE_THROWS_WITH(parse(j), StartsWith("test.json: " + field) && Contains(what));
  };
  rejects(R"({"width": 8})", "render.width", "[16, 8192]");
  rejects(R"({"height": 10000})", "render.height", "[16, 8192]");
  rejects(R"({"width": 640.5})", "render.width", "integer");
  rejects(R"({"width": "640"})", "render.width", "integer");
  rejects(R"({"particles": 1})", "render.particles", "true or false");
  rejects(R"({"surface": "yes"})", "render.surface", "true or false");
  rejects(R"({"terrain": null})", "render.terrain", "true or false");
  rejects(R"({"zoom": 2})", "render.zoom", "unknown field");
  rejects(R"({"camera": {"position": [1, 1, 1]}})", "render.camera.target", "together");
  rejects(R"({"camera": {"target": [1, 1, 1]}})", "render.camera.position", "together");
  rejects(R"({"camera": {"position": [1, 1], "target": [0, 0, 0]}})", "render.camera.position", "3 numbers");
  rejects(R"({"camera": {"position": [1, 1, 1], "target": [1, 1, 1]}})", "render.camera.target", "must differ");
  rejects(R"({"camera": {"fov_deg": 0.5}})", "render.camera.fov_deg", "[1, 170]");
  rejects(R"({"camera": {"fov_deg": 175}})", "render.camera.fov_deg", "[1, 170]");
  rejects(R"({"camera": {"up": [0, 1, 0]}})", "render.camera.up", "unknown field");
  rejects(R"({"camera": [0, 1, 0]})", "render.camera", "expected an object");
  rejects(R"(true)", "render", "expected an object");
}
