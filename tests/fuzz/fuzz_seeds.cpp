// fuzz_seeds.cpp - writes the seed inputs that no bundled file provides into DIR/<target>/
// (scripts/fuzz.sh adds the bundled scenes, meshes and pictures): checkpoints of the checkpoint
// target's scene at a few steps, raw and as framed payloads (fuzz_inputs.h), and small OBJ meshes.
//   fuzz_seeds DIR
#include "fuzz_inputs.h"

#include "fluid/checkpoint.h"
#include "fluid/scene.h"
#include "fluid/simulation.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace fs = std::filesystem;

namespace {
void put(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}
std::string get(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seeds DIR\n");
    return 2;
  }
  try {
    const fs::path dir = argv[1];
    fs::create_directories(dir / "checkpoint");
    fs::create_directories(dir / "obj");
    fluid::Simulation sim(fluid::parse_scene(fluid::fuzz::kCheckpointScene));
    for (int steps : {0, 3, 12}) {  // before, during and after the emitter's first particles
      while (sim.steps() < static_cast<std::uint64_t>(steps)) sim.step();
      const fs::path file = dir / "checkpoint" / ("file_" + std::to_string(steps) + ".ckpt");
      sim.save_checkpoint(file.string());
      const std::string bytes = get(file);
      put(dir / "checkpoint" / ("payload_" + std::to_string(steps)), "\x01" + bytes.substr(28));
    }
    put(dir / "obj" / "quad.obj", "v 0 0.1 0\nv 1 0.2 0\nv 1 0.3 1\nv 0 0.2 1\nf 1 2 3 4\n");
    put(dir / "obj" / "tris.obj",
        "# two triangles, normals and texture coordinates\nv 0 0 0\nv 1 0.5 0\nv 0 0.5 1\nv 1 1 1\n"
        "vt 0 0\nvt 1 0\nvn 0 1 0\ng a\nf 1/1/1 2/2/1 3/1/1\nf -1 -2 -3\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
