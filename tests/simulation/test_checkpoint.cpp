// Checkpoints (checkpoint.h, Simulation::save_checkpoint / load_checkpoint, RunConfig::resume),
// the atomic writes every output goes through (atomic_file.h) and ParaView's files (outputs.h:
// .vtp, .pvd). All on the CPU reference. (tests/apps/resume_runs.cmake runs fluidsim --resume, with
// runs killed by SIGKILL.)
#include "fluid/atomic_file.h"
#include "fluid/checkpoint.h"
#include "fluid/simulation.h"
#include "temp_dir.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <string>

using namespace fluid;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

// A small dam break with an emitter that starts mid-run, an adaptive step and outputs every
// few steps: 128 seeded particles and 14 emitted. On either solver (DFSPH at its CFL factor 0.5).
Scene emitting_scene(Solver solver = Solver::Wcsph) {
  Scene sc = load_scene(FLUID_SOURCE_DIR "/scenes/dam_break.json");
  sc.name = "emitting";
  sc.fluid.solver = solver;
  if (solver == Solver::Dfsph) sc.time.cfl = 0.5;
  sc.domain = {{0.0, 0.0, 0.0}, {0.4, 0.3, 0.1}};
  sc.fluid.spacing = 0.02;
  sc.blocks = {{{0.0, 0.0, 0.0}, {0.08, 0.16, 0.08}}};
  Emitter e;
  e.position = {0.3, 0.25, 0.05};
  e.direction = {0.0, -1.0, 0.0};
  e.speed = 1.0;
  e.radius = 0.03;
  e.rate = 350.0;  // about the rest density of a stream of this speed and radius
  e.start = 0.004;
  e.stop = 0.044;
  sc.emitters = {e};
  sc.time.duration = 0.05;
  sc.output.every = 0.004;
  sc.output.particles = true;
  sc.output.surface = true;
  validate_scene(sc);
  return sc;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void same_particles(const Snapshot& a, const Snapshot& b) {
  REQUIRE(a.particles.size() == b.particles.size());
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    REQUIRE(a.particles[i].id == b.particles[i].id);
    REQUIRE(a.particles[i].position == b.particles[i].position);  // bit for bit
    REQUIRE(a.particles[i].velocity == b.particles[i].velocity);
    REQUIRE(a.density[i] == b.density[i]);
  }
}

// Every output file of a run's folder, name -> bytes (not summary.json or the checkpoint, whose
// wall times differ run to run).
std::map<std::string, std::string> outputs_of(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name != "summary.json" && name != kCheckpointFile) files[name] = read_all(e.path());
  }
  return files;
}

}  // namespace

TEST_CASE("a checkpoint file holds every field and refuses what is not one", "[checkpoint]") {
  test::TempDir dir;
  Checkpoint c;
  c.scene_name = "s";
  c.scene_hash = 0x0123456789abcdefull;
  c.backend = "cpu";
  c.capacity = 7;
  c.particles = {{{1.0 / 3.0, -2.0, 1e-300}, 4, {0.1, 0.2, -0.3}}, {{5.0, 6.0, 7.0}, 9, {8.0, 9.0, 10.0}}};
  c.density = {1000.5, 999.25};
  c.pressure = {1.5, 0.0};
  c.dfsph_warm = {0.25, 1e-7, 0.0, 3e-9};
  c.step = {3.5, 4.5, 1e-4, 2};
  c.time = 0.1 + 0.2;
  c.steps = 1234;
  c.emitted = {5, 0, 17};
  c.has_run = true;
  c.output_index = 1;
  c.next_output = 0.3125;
  c.dt = 2.5e-4;
  c.last_was_output = false;
  c.max_speed = 3.0;
  c.nan_count = 1;
  c.wall_time = 12.5;
  c.passes = {{"density", 10.0, 3}};
  StatsRow row;
  row.step = 12, row.time = 0.25, row.min = {-1.0, 0.0, 1.0}, row.penetrations = 2;
  c.stats_rows = {row};
  const std::string path = dir.file("c.bin");
  write_checkpoint(path, c);
  CHECK_FALSE(fs::exists(temp_path_for(path)));
  const Checkpoint r = read_checkpoint(path);
  CHECK(r.scene_name == c.scene_name);
  CHECK(r.scene_hash == c.scene_hash);
  CHECK(r.backend == c.backend);
  CHECK(r.capacity == c.capacity);
  REQUIRE(r.particles.size() == 2);
  CHECK(r.particles[0].position == c.particles[0].position);
  CHECK(r.particles[1].velocity == c.particles[1].velocity);
  CHECK(r.particles[1].id == 9);
  CHECK(r.density == c.density);
  CHECK(r.pressure == c.pressure);
  CHECK(r.dfsph_warm == c.dfsph_warm);
  CHECK(r.step.max_speed == 3.5);
  CHECK(r.step.max_accel == 4.5);
  CHECK(r.step.dt == 1e-4);
  CHECK(r.step.n_active == 2);
  CHECK(r.time == c.time);
  CHECK(r.steps == 1234);
  CHECK(r.emitted == c.emitted);
  CHECK(r.has_run);
  CHECK(r.output_index == 1);
  CHECK(r.next_output == 0.3125);
  CHECK(r.dt == 2.5e-4);
  CHECK_FALSE(r.last_was_output);
  CHECK(r.max_speed == 3.0);
  CHECK(r.nan_count == 1);
  CHECK(r.wall_time == 12.5);
  REQUIRE(r.passes.size() == 1);
  CHECK(r.passes[0].name == "density");
  CHECK(r.passes[0].runs == 3);
  REQUIRE(r.stats_rows.size() == 1);
  CHECK(stats_line(r.stats_rows[0]) == stats_line(row));

  const std::string bytes = read_all(path);
  const auto write = [&](const std::string& b) {
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(b.data(), static_cast<std::streamsize>(b.size()));
  };
  CHECK_THROWS_WITH(read_checkpoint(dir.file("none.bin")), Contains("no checkpoint at"));
  write(bytes.substr(0, bytes.size() - 1));
  CHECK_THROWS_WITH(read_checkpoint(path), Contains("is truncated"));
  write(bytes.substr(0, 20));
  CHECK_THROWS_WITH(read_checkpoint(path), Contains("is truncated"));
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x10;
  write(flipped);
  CHECK_THROWS_WITH(read_checkpoint(path), Contains("its checksum does not match"));
  std::string other_version = bytes;
  other_version[8] = 1;
  write(other_version);
  CHECK_THROWS_WITH(read_checkpoint(path),
                    Contains("has version 1; this build reads " + std::to_string(kCheckpointVersion)));
  write("ply\nformat binary_little_endian 1.0\n");
  CHECK_THROWS_AS(read_checkpoint(path), CheckpointError);
  CHECK_THROWS_WITH(read_checkpoint(path), Contains("is not a fluid checkpoint"));
}

TEST_CASE("Simulation continues from a checkpoint bit for bit, emitters included", "[checkpoint][simulation]") {
  // On both solvers: DFSPH's solves start from the warm starts the checkpoint holds.
  const Solver solver = GENERATE(Solver::Wcsph, Solver::Dfsph);
  INFO((solver == Solver::Dfsph ? "DFSPH" : "WCSPH"));
  test::TempDir dir;
  const Scene sc = emitting_scene(solver);
  REQUIRE_FALSE(sc.time.dt.has_value());  // an adaptive step
  Simulation a(sc);
  a.advance(0.01);  // the emitter has started
  const std::string path = dir.file("mid.ckpt");
  a.save_checkpoint(path);
  const double t_saved = a.time();
  const std::uint64_t steps_saved = a.steps();
  a.advance(0.02);  // the emitter still running

  Simulation b(sc);
  b.load_checkpoint(path);
  CHECK(b.time() == t_saved);
  CHECK(b.steps() == steps_saved);
  b.advance(0.02);
  CHECK(b.steps() == a.steps());
  CHECK(b.time() == a.time());
  const Snapshot sa = a.snapshot(), sb = b.snapshot();
  CHECK(sa.particles.size() > 128);  // emitted since the checkpoint too
  same_particles(sa, sb);

  // In memory, the same; a checkpoint after loading is the one loaded.
  Simulation c(sc);
  c.restore(read_checkpoint(path));
  const Checkpoint again = c.checkpoint();
  CHECK(again.steps == steps_saved);
  CHECK(again.particles.size() == read_checkpoint(path).particles.size());
  CHECK(again.dfsph_warm == read_checkpoint(path).dfsph_warm);
  if (solver == Solver::Wcsph) {
    CHECK(again.dfsph_warm.empty());
    return;
  }
  // DFSPH's warm starts: two a live particle, some of them set; without them the same
  // checkpoint goes on to other bits (its solves start from zero).
  Checkpoint cold = read_checkpoint(path);
  REQUIRE(cold.dfsph_warm.size() == 2 * cold.particles.size());
  CHECK(std::any_of(cold.dfsph_warm.begin(), cold.dfsph_warm.end(), [](double w) { return w > 0.0; }));
  cold.dfsph_warm.clear();
  Simulation d(sc);
  d.restore(cold);
  d.advance(0.02);
  const Snapshot sd = d.snapshot();
  bool differs = sd.particles.size() != sa.particles.size();
  for (std::size_t i = 0; !differs && i < sd.particles.size(); ++i)
    differs = sd.particles[i].position != sa.particles[i].position;
  CHECK(differs);
  // A WCSPH scene refuses DFSPH's warm starts (another fingerprint first: the solver differs).
  CHECK_THROWS_WITH(Simulation(emitting_scene()).restore(read_checkpoint(path)), Contains("another version"));
}

TEST_CASE("a checkpoint of another scene or capacity is refused, the simulation left as it was",
          "[checkpoint][simulation]") {
  test::TempDir dir;
  const Scene sc = emitting_scene();
  Simulation a(sc);
  a.advance(0.006);
  const std::string path = dir.file("a.ckpt");
  a.save_checkpoint(path);

  Scene renamed = sc;
  renamed.name = "other";
  Simulation other_name(renamed);
  CHECK_THROWS_WITH(other_name.load_checkpoint(path), Contains("is of scene 'emitting', not 'other'"));
  Scene stiffer = sc;
  stiffer.fluid.stiffness *= 2.0;
  Simulation other_version(stiffer);
  CHECK_THROWS_WITH(other_version.load_checkpoint(path), Contains("another version of scene 'emitting'"));
  CHECK(other_version.steps() == 0);
  CHECK(other_version.snapshot().particles.size() == 128);
  SimulationOptions bigger;
  bigger.capacity = static_cast<std::uint32_t>(sc.capacity() + 10);
  Simulation other_capacity(sc, bigger);
  CHECK_THROWS_WITH(other_capacity.load_checkpoint(path),
                    Contains("particle slots (backend cpu); this one has " + std::to_string(sc.capacity() + 10)));
  // The render settings are not the simulation's: a checkpoint loads into a scene drawn otherwise.
  Scene drawn = sc;
  drawn.render.width = 320;
  Simulation other_picture(drawn);
  CHECK_NOTHROW(other_picture.load_checkpoint(path));
  CHECK(scene_fingerprint(other_picture.plan()) == scene_fingerprint(a.plan()));
}

TEST_CASE("a run stopped at a step limit and resumed writes the uninterrupted run's bytes", "[checkpoint][runner]") {
  const Solver solver = GENERATE(Solver::Wcsph, Solver::Dfsph);
  INFO((solver == Solver::Dfsph ? "DFSPH" : "WCSPH"));
  test::TempDir dir;
  const Scene sc = emitting_scene(solver);
  RunConfig whole;
  whole.out_dir = (dir.path / "whole").string();
  const RunSummary w = Simulation(sc).run(whole);
  REQUIRE(w.steps > 40);

  RunConfig part = whole;
  part.out_dir = (dir.path / "part").string();
  part.steps = 23;  // between two outputs
  Simulation(sc).run(part);
  CHECK(fs::exists(dir.path / "part" / kCheckpointFile));
  RunConfig rest;
  rest.out_dir = part.out_dir;
  rest.resume = true;
  const RunSummary r = Simulation(sc).run(rest);
  CHECK(r.resumed_from_step == std::optional<std::uint64_t>(23));
  CHECK(r.steps == w.steps);
  CHECK(r.simulated_time == w.simulated_time);
  CHECK(r.max_speed == w.max_speed);
  const auto a = outputs_of(dir.path / "whole"), b = outputs_of(dir.path / "part");
  CHECK(a.size() == b.size());
  CHECK(a.count("particles.pvd") == 1);
  CHECK(a.count("surface_00003.vtp") == 1);
  for (const auto& [name, bytes] : a) {
    INFO(name);
    REQUIRE(b.count(name) == 1);
    CHECK(b.at(name) == bytes);
  }

  // Written by another backend: refused, naming it.
  Checkpoint c = read_checkpoint((dir.path / "part" / kCheckpointFile).string());
  c.backend = "vulkan";
  write_checkpoint((dir.path / "part" / kCheckpointFile).string(), c);
  CHECK_THROWS_WITH(Simulation(sc).run(rest),
                    Contains("written by the vulkan backend, this run's is cpu (resume it with --backend vulkan)"));
  // Without checkpoints, none.
  RunConfig none = whole;
  none.out_dir = (dir.path / "none").string();
  none.checkpoints = false;
  none.steps = 5;
  Simulation(sc).run(none);
  CHECK_FALSE(fs::exists(dir.path / "none" / kCheckpointFile));
  CHECK(fs::exists(dir.path / "none" / "particles_00000.vtp"));
}

TEST_CASE("the .vtp files hold the snapshot and the mesh, the .pvd names them with their times",
          "[checkpoint][outputs]") {
  test::TempDir dir;
  const Scene sc = emitting_scene();
  RunConfig config;
  config.out_dir = dir.path.string();
  config.steps = 12;
  Simulation sim(sc);
  sim.run(config);
  const Snapshot last = sim.snapshot();
  const SurfaceMesh mesh = sim.surface();
  // The index: one DataSet per output, at its stats.csv time, naming its file.
  const std::string pvd = read_all(dir.path / "particles.pvd");
  CHECK_THAT(pvd, Contains("<VTKFile type=\"Collection\""));
  std::ifstream csv(dir.path / "stats.csv");
  std::string line;
  std::getline(csv, line);
  std::size_t outputs = 0;
  for (; std::getline(csv, line); ++outputs) {
    const std::string time = line.substr(line.find(',') + 1, line.find(',', line.find(',') + 1) - line.find(',') - 1);
    char file[64];
    std::snprintf(file, sizeof file, "particles_%05zu.vtp", outputs);
    CHECK_THAT(pvd, Contains("<DataSet timestep=\"" + time + "\" group=\"\" part=\"0\" file=\"" + file + "\"/>"));
    CHECK(fs::exists(dir.path / file));
  }
  CHECK(outputs >= 3);
  const std::regex dataset("<DataSet ");
  CHECK(static_cast<std::size_t>(
            std::distance(std::sregex_iterator(pvd.begin(), pvd.end(), dataset), std::sregex_iterator())) == outputs);

  // The last output's particles: the header's offsets and the arrays' bytes.
  char name[64];
  std::snprintf(name, sizeof name, "particles_%05zu.vtp", outputs - 1);
  const std::string v = read_all(dir.path / name);
  const std::size_t n = last.particles.size();
  CHECK_THAT(v, Contains("<Piece NumberOfPoints=\"" + std::to_string(n) + "\" NumberOfVerts=\"" + std::to_string(n)));
  const std::size_t data = v.find("<AppendedData encoding=\"raw\">\n   _") + 34;
  const auto array_at = [&](const std::string& array) {
    const std::size_t at = v.find("Name=\"" + array + "\"");
    REQUIRE(at != std::string::npos);
    const std::size_t off = v.find("offset=\"", at) + 8;
    const std::uint64_t offset = std::stoull(v.substr(off, v.find('"', off) - off));
    std::uint64_t bytes = 0;
    std::memcpy(&bytes, v.data() + data + offset, 8);  // (little-endian hosts)
    return std::pair<std::size_t, std::uint64_t>(data + offset + 8, bytes);
  };
  const auto f32 = [&](std::size_t at) {
    float f;
    std::memcpy(&f, v.data() + at, 4);
    return f;
  };
  const auto [points, points_bytes] = array_at("Points");
  const auto [velocity, velocity_bytes] = array_at("velocity");
  const auto [density, density_bytes] = array_at("density");
  const auto [ids, ids_bytes] = array_at("id");
  CHECK(points_bytes == 12 * n);
  CHECK(velocity_bytes == 12 * n);
  CHECK(density_bytes == 4 * n);
  CHECK(ids_bytes == 4 * n);
  for (std::size_t i = 0; i < n; i += 17) {
    CHECK(f32(points + 12 * i + 4) == static_cast<float>(last.particles[i].position.y));
    CHECK(f32(velocity + 12 * i) == static_cast<float>(last.particles[i].velocity.x));
    CHECK(f32(density + 4 * i) == static_cast<float>(last.density[i]));
    std::uint32_t id;
    std::memcpy(&id, v.data() + ids + 4 * i, 4);
    CHECK(id == last.particles[i].id);
  }
  const std::string tail = "\n  </AppendedData>\n</VTKFile>\n";
  CHECK(v.substr(v.size() - tail.size()) == tail);

  std::snprintf(name, sizeof name, "surface_%05zu.vtp", outputs - 1);
  const std::string s = read_all(dir.path / name);
  CHECK_THAT(s, Contains("NumberOfPoints=\"" + std::to_string(mesh.positions.size())));
  CHECK_THAT(s, Contains("NumberOfPolys=\"" + std::to_string(mesh.triangles.size()) + "\""));
  CHECK_THAT(s, Contains("<PointData Normals=\"Normals\">"));
  CHECK(fs::file_size(dir.path / name) > 36 * mesh.positions.size());
}

TEST_CASE("a file is written whole under its name or not at all", "[checkpoint][outputs]") {
  test::TempDir dir;
  const std::string path = dir.file("a.txt");
  CHECK(temp_path_for(path) == dir.file(".a.txt.tmp"));
  CHECK(is_temp_name(".a.txt.tmp"));
  CHECK_FALSE(is_temp_name("a.txt.tmp"));
  CHECK_FALSE(is_temp_name(".a.txt"));
  write_file_atomically(path, std::string_view("old\n"));
  CHECK_THROWS_WITH(write_file_atomically(path,
                                          [](std::ostream& out) {
                                            out << "half";
                                            throw std::runtime_error("the writer failed");
                                          }),
                    "the writer failed");
  CHECK(read_all(path) == "old\n");
  CHECK_FALSE(fs::exists(temp_path_for(path)));
  CHECK_THROWS_WITH(write_file_atomically(dir.file("no/such/dir/b.txt"), std::string_view("x")),
                    Contains("cannot write " + dir.file("no/such/dir/b.txt") + ": cannot open"));

  // stats.csv is rewritten whole: a resumed run's rows first.
  StatsRow r;
  r.step = 1;
  StatsCsv csv(dir.file("stats.csv"), {r});
  r.step = 2;
  csv.write(r);
  CHECK(read_all(dir.path / "stats.csv") ==
        "step,time_s,dt_s,kinetic_energy_J,max_speed_m_s,min_x_m,min_y_m,min_z_m,max_x_m,max_y_m,max_z_m,"
        "min_clearance_m,penetrations,density_error_mean,density_error_max,iterations_divergence,iterations_density,"
        "dt_bound\n" +
            stats_line(csv.rows()[0]) + stats_line(csv.rows()[1]));
  CHECK(csv.rows().size() == 2);
}
