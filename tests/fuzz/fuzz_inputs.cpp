// fuzz_inputs.cpp - the fuzz targets' bodies (fuzz_inputs.h).
#include "fuzz_inputs.h"

#include "fluid/checkpoint.h"
#include "fluid/image.h"
#include "fluid/scene.h"
#include "fluid/simulation.h"
#include "fluid/terrain.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <unistd.h>

namespace fluid::fuzz {
namespace {

void write_file(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (size > 0) out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) throw std::logic_error("fuzz: cannot write the scratch file " + path);  // not a finding: the harness's
}

// A scene whose terrain is the scratch file of `target`: `source` is the terrain's JSON with
// PATH where the file's name goes.
Scene terrain_scene(const std::string& path, std::string source) {
  const auto at = source.find("PATH");
  source.replace(at, 4, std::filesystem::path(path).filename().string());
  const std::string text = R"({"name": "fuzz_terrain", "domain": {"min": [0, 0, 0], "max": [1, 1, 1]},
    "fluid": {"spacing": 0.1}, "blocks": [{"min": [0.2, 0.8, 0.2], "max": [0.4, 1.0, 0.4]}],
    "time": {"duration": 0.1}, "terrain": )" +
                           source + "}";
  // Paths are relative to the scene file: a scene beside the scratch file.
  return parse_scene(text, (std::filesystem::path(path).parent_path() / "fuzz_terrain.json").string());
}

}  // namespace

std::string scratch_path(const char* target) {
  static const std::filesystem::path dir = [] {
    std::error_code ec;
    const std::filesystem::path shm = "/dev/shm";
    return std::filesystem::is_directory(shm, ec) ? shm : std::filesystem::temp_directory_path();
  }();
  return (dir / ("fluid_fuzz_" + std::string(target) + "_" + std::to_string(::getpid()))).string();
}

const char* const kCheckpointScene = R"({
  "name": "fuzz_checkpoint",
  "domain": {"min": [0, 0, 0], "max": [0.4, 0.4, 0.2]},
  "fluid": {"spacing": 0.04},
  "terrain": {"resolution": [8, 4], "shapes": [{"type": "slope", "angle_deg": 10, "point": [0.2, 0], "direction": [-1, 0]}]},
  "blocks": [{"min": [0.04, 0.12, 0.04], "max": [0.16, 0.32, 0.16]}],
  "emitters": [{"position": [0.3, 0.3, 0.1], "direction": [0, -1, 0], "speed": 1, "radius": 0.04, "rate": 200,
                "start": 0.002, "stop": 0.02}],
  "time": {"duration": 0.05, "dt": 0.001},
  "output": {"every": 0.01}
})";

void scene(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const Scene s = parse_scene(text, "fuzz.json");
    validate_scene(s);
  } catch (const SceneError&) {
  }
}

Simulation& checkpoint_simulation() {
  static const std::unique_ptr<Simulation> sim = std::make_unique<Simulation>(parse_scene(kCheckpointScene));
  return *sim;
}

void checkpoint(const std::uint8_t* data, std::size_t size) {
  static const std::string path = scratch_path("checkpoint");
  Simulation& sim = checkpoint_simulation();
  if (size > 0 && (data[0] & 1u) != 0u) {
    const std::string file = checkpoint_frame(std::string(reinterpret_cast<const char*>(data + 1), size - 1));
    write_file(path, reinterpret_cast<const std::uint8_t*>(file.data()), file.size());
  } else {
    write_file(path, data, size);
  }
  try {
    sim.load_checkpoint(path);
    sim.step();  // what a resumed run does next
  } catch (const CheckpointError&) {
  }
}

void png(const std::uint8_t* data, std::size_t size) {
  static const std::string path = scratch_path("png") + ".png";
  write_file(path, data, size);
  try {
    const Image image = read_png(path);
    if (image.rgba.size() != std::size_t{4} * image.width * image.height)
      throw std::logic_error("read_png: " + std::to_string(image.rgba.size()) + " bytes for " +
                             std::to_string(image.width) + " x " + std::to_string(image.height));
  } catch (const std::runtime_error&) {
    return;
  }
  try {
    (void)build_height_field(terrain_scene(path, R"({"png": {"path": "PATH", "height_scale": 0.5}})"));
  } catch (const SceneError&) {
  }
}

void obj(const std::uint8_t* data, std::size_t size) {
  static const std::string path = scratch_path("obj") + ".obj";
  write_file(path, data, size);
  try {
    (void)build_height_field(terrain_scene(path, R"({"resolution": [32, 32], "mesh": {"path": "PATH"}})"));
  } catch (const SceneError&) {
  }
}

}  // namespace fluid::fuzz
