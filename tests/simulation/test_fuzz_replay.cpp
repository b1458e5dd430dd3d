// The fuzz targets' past findings (tests/data/fuzz/<target>/, each file one input that once
// crashed, leaked or threw something other than the reader's documented error) replayed through
// the same functions the libFuzzer executables call (tests/fuzz/fuzz_inputs.h, scripts/fuzz.sh):
// each must now be accepted or refused with the documented error. Plus the readers' refusals
// that the harness counts as no finding, checked to be the documented ones with their messages.
#include "fluid/checkpoint.h"
#include "fluid/scene.h"
#include "fluid/simulation.h"
#include "fuzz_inputs.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <string>
#include <vector>

using namespace fluid;
namespace fs = std::filesystem;

namespace {

using Target = void (*)(const std::uint8_t*, std::size_t);
const std::map<std::string, Target> kTargets = {
    {"scene", fuzz::scene}, {"checkpoint", fuzz::checkpoint}, {"png", fuzz::png}, {"obj", fuzz::obj}};

std::vector<std::uint8_t> bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("every past fuzz finding is now accepted or refused with the reader's documented error", "[fuzz]") {
  const fs::path root = FLUID_SOURCE_DIR "/tests/data/fuzz";
  std::size_t replayed = 0;
  for (const auto& [name, target] : kTargets) {
    if (!fs::is_directory(root / name)) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(root / name))
      if (e.is_regular_file() && e.path().filename() != "README.md") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      INFO(name << " finding " << f.filename().string());
      const std::vector<std::uint8_t> b = bytes_of(f);
      CHECK_NOTHROW(target(b.data(), b.size()));
      ++replayed;
    }
  }
  CHECK(replayed > 0);
}

TEST_CASE("the fuzz targets run their readers to the end on valid input and refuse garbage by name", "[fuzz]") {
  // A valid scene, mesh and framed checkpoint pass through without an error; garbage is refused
  // with the documented error type (which the targets swallow: here it must be that one).
  const std::string scene_text = fuzz::kCheckpointScene;
  CHECK_NOTHROW(fuzz::scene(reinterpret_cast<const std::uint8_t*>(scene_text.data()), scene_text.size()));
  const std::string mesh = "v 0 0.1 0\nv 1 0.2 0\nv 1 0.3 1\nf 1 2 3\n";
  CHECK_NOTHROW(fuzz::obj(reinterpret_cast<const std::uint8_t*>(mesh.data()), mesh.size()));
  const std::string garbage = "\x01not a checkpoint payload";
  CHECK_NOTHROW(fuzz::checkpoint(reinterpret_cast<const std::uint8_t*>(garbage.data()), garbage.size()));
  CHECK_THROWS_AS(read_checkpoint(FLUID_SOURCE_DIR "/scenes/dam_break.json"), CheckpointError);
}

TEST_CASE("a checkpoint whose checksum holds but whose values a step cannot take is refused by name", "[fuzz]") {
  // The checkpoint target's first finding: a framed payload with a NaN position passed
  // check_checkpoint, and the step's collision turned it into a grid cell (undefined behaviour).
  Simulation sim(parse_scene(fuzz::kCheckpointScene));
  for (int i = 0; i < 3; ++i) sim.step();
  const Checkpoint good = sim.checkpoint();
  CHECK_NOTHROW(sim.restore(good));
  Checkpoint c = good;
  c.particles[5].position.y = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(sim.restore(c), Catch::Matchers::Contains("the position of particle 5 is not a finite number"));
  c = good;
  c.particles[2].velocity.x = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(sim.restore(c), Catch::Matchers::Contains("the velocity of particle 2 is not a finite number"));
  c = good;
  c.particles[1].position.x = 1e6;
  CHECK_THROWS_WITH(sim.restore(c), Catch::Matchers::Contains("particle 1 lies outside the scene's domain"));
  c = good;
  c.dt = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(sim.restore(c), CheckpointError);
}
