// fluidbench - per-pass cost of the SPH step on each backend, and how far Vulkan is from the
// CPU reference pass by pass. A benchmark, not a test: it asserts nothing about time.
//
//   fluidbench [--backends cpu,vulkan,d3d11] [--particles 16384,65536] [--steps 10] [--repeat 3]
//              [--warmup 20] [--out DIR] [--no-compare] [--terrain] [--surface] [--viscosity MU]
//              [--no-boundary]
//              [--pressure-force conservative|paper] [--scene FILE] [--kernels round,anisotropic]
//
// With --surface, each backend also extracts the liquid's surface `repeat` times after the
// timed steps, and a second table gives the surface passes' milliseconds per extraction, the
// mesh's size and the extraction's share of a frame (one step plus one extraction); --kernels
// measures each scene with round and / or anisotropic kernels (surface.anisotropic) side by side.
// Scene: a dam break (a block of water at rest in the left third of a box) with the requested
// particle count; timings start after `warmup` steps, when the column is collapsing. With
// --scene, that scene file instead, at its own particle count (--particles and the bench liquid's
// options do not apply): e.g. the default run's scenes/dam_break.json after --warmup 500 steps.
#include "fluid/compare.h"
#include "fluid/plan.h"
#include "fluid/policy.h"
#include "fluid/scene.h"
#include "fluid/simulation.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using namespace fluid;

namespace {

// A block of nx * ny * nz particles, the count split over the axes as evenly as possible
// (y twice x for a column): exact for powers of two, the nearest lattice otherwise.
Scene bench_scene(std::uint32_t particles, bool terrain, double viscosity, PressureForce force, bool boundary) {
  const double s = 0.02;
  const double a = std::cbrt(particles / 2.0);
  auto nx = static_cast<std::uint32_t>(std::max(1.0, std::round(a)));
  auto ny = 2 * nx;
  auto nz = static_cast<std::uint32_t>(std::max(1.0, std::round(particles / double(nx * ny))));
  if ((particles & (particles - 1)) == 0) {  // power of two: 2^k split round-robin y, x, z
    std::uint32_t e[3] = {0, 0, 0};
    for (std::uint32_t k = 0, bits = static_cast<std::uint32_t>(std::log2(particles)); k < bits; ++k) e[(k + 1) % 3]++;
    nx = 1u << e[0], ny = 1u << e[1], nz = 1u << e[2];
  }
  Scene sc;
  sc.name = "bench_" + std::to_string(particles) + (terrain ? "_terrain" : "");
  const glm::dvec3 block(nx * s, ny * s, nz * s);
  // With terrain, the block starts 0.1 m up, over a rough floor (a plane at 0.05 m plus noise
  // of 4 cm at a 5 cm wavelength) on a 4 mm height map.
  const double lift = terrain ? 0.1 : 0.0;
  sc.domain = {{0.0, 0.0, 0.0}, {3.0 * block.x, 1.5 * block.y + lift, block.z}};
  sc.blocks = {{{0.0, lift, 0.0}, block + glm::dvec3(0.0, lift, 0.0)}};
  if (terrain) {
    sc.terrain.source = TerrainSource::Shapes;
    sc.terrain.min = {0.0, 0.0};
    sc.terrain.max = {sc.domain.max.x, sc.domain.max.z};
    sc.terrain.resolution = {static_cast<unsigned>(std::ceil(sc.domain.max.x / 0.004)),
                             static_cast<unsigned>(std::ceil(sc.domain.max.z / 0.004))};
    TerrainShape plane, noise;
    plane.type = ShapeType::Plane;
    plane.height = 0.05;
    noise.type = ShapeType::Noise;
    noise.amplitude = 0.04;
    noise.wavelength = 0.05;
    sc.terrain.shapes = {plane, noise};
  }
  sc.fluid.spacing = s;
  sc.fluid.stiffness = 1000.0;
  sc.fluid.viscosity = viscosity;
  sc.fluid.pressure_force = force;
  sc.boundary.particles = boundary;
  sc.time.cfl = 0.4;
  validate_scene(sc);
  return sc;
}

struct Row {
  std::string backend, device, kernels = "round";
  std::uint32_t particles = 0;
  double wall_ns = 0.0;                                 // median over repeats, ns per particle-step, whole step
  std::vector<std::pair<std::string, double>> pass_ns;  // median, ns per particle-step
  // With --surface: medians per extraction.
  double step_ms = 0.0, surface_wall_ms = 0.0;
  std::vector<std::pair<std::string, double>> surface_ms;
  std::size_t vertices = 0, triangles = 0;
  double geometry_wall_ms = 0.0, geometry_gpu_ms = 0.0;         // the geometry-shader route, where there is one
  std::vector<std::pair<std::string, double>> geometry_passes;  // its passes' GPU ms, last repeat
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

Row measure(const std::string& name, const Scene& scene, int warmup, int steps, int repeat, bool surface) {
  SimulationOptions options;
  options.backend = name;
  options.surface = surface;
  Simulation sim(scene, options);
  Backend* const b = &sim.backend();  // the timings are the backend's
  for (int i = 0; i < warmup; ++i) sim.step();
  const std::uint32_t particles = sim.plan().n_particles;
  Row row;
  row.backend = name, row.device = b->device_name(), row.particles = particles;
  std::vector<double> walls;
  std::map<std::string, std::vector<double>> per_pass;
  const double n = static_cast<double>(particles) * steps;
  for (int r = 0; r < repeat; ++r) {
    b->reset_timings();
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < steps; ++i) sim.step();
    walls.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / n);
    for (const auto& t : b->pass_timings())
      if (t.runs > 0) per_pass[t.name].push_back(t.total_ms * 1e6 / n);
  }
  row.wall_ns = median(walls);
  row.step_ms = row.wall_ns * static_cast<double>(particles) * 1e-6;
  for (const auto& t : b->pass_timings())
    if (t.runs > 0) row.pass_ns.push_back({t.name, median(per_pass[t.name])});
  if (!surface) return row;
  std::vector<double> surface_walls;
  std::map<std::string, std::vector<double>> surface_passes;
  for (int r = 0; r < repeat; ++r) {
    b->reset_timings();
    const auto t0 = std::chrono::steady_clock::now();
    const SurfaceMesh mesh = sim.surface();
    surface_walls.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    row.vertices = mesh.positions.size(), row.triangles = mesh.triangles.size();
    for (const auto& t : b->pass_timings())
      if (t.runs > 0) surface_passes[t.name].push_back(t.total_ms);
  }
  row.surface_wall_ms = median(surface_walls);
  for (const auto& t : b->pass_timings())
    if (t.runs > 0) row.surface_ms.push_back({t.name, median(surface_passes[t.name])});
  if (b->has_geometry_shader_route()) {
    // Each repeat on a fresh backend of the same state: on lavapipe, every timestamp after the
    // first draw through the geometry stage reads ~0, so only a backend's first one counts.
    const State state = b->get_state();
    std::vector<double> walls_gs, gpu_gs;
    for (int r = 0; r < repeat; ++r) {
      auto fresh = make_backend(name, b->plan());
      fresh->set_state(state);
      const auto t0 = std::chrono::steady_clock::now();
      fresh->surface_geometry_shader();
      walls_gs.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      double ms = 0.0;
      for (const auto& t : fresh->pass_timings()) ms += t.total_ms;
      gpu_gs.push_back(ms);
      row.geometry_passes.clear();
      for (const auto& t : fresh->pass_timings())
        if (t.runs > 0) row.geometry_passes.push_back({t.name, t.total_ms});
    }
    row.geometry_wall_ms = median(walls_gs), row.geometry_gpu_ms = median(gpu_gs);
  }
  return row;
}

// Each pass once on backend `got` and on `ref` from the same state: the CPU reference's after
// `warmup` steps, then `ref`'s output of the pass before.
std::vector<std::pair<std::string, FieldDiff>> compare_passes(const Scene& scene, int warmup, const std::string& got,
                                                              const std::string& ref) {
  SimulationOptions options;  // the CPU reference
  Simulation cpu(scene, options);
  for (int i = 0; i < warmup; ++i) cpu.step();
  State input = cpu.backend().get_state();
  const Plan& plan = cpu.plan();
  auto a = make_backend(ref, plan), b = make_backend(got, plan);  // the same plan, terrain included
  std::vector<std::pair<std::string, FieldDiff>> out;
  for (std::size_t i = 0; i < plan.passes.size(); ++i) {
    a->set_state(input);
    b->set_state(input);
    a->run_passes(i, i + 1);
    b->run_passes(i, i + 1);
    State r = a->get_state();
    for (const auto& d : diff_pass_outputs(plan.passes[i], r, b->get_state())) out.push_back({plan.passes[i].name, d});
    input = std::move(r);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fluidbench: per-pass ns per particle-step of each backend"};
  std::vector<std::string> backends = backend_names();
  std::vector<std::uint32_t> counts{16384, 65536};
  int steps = 10, repeat = 3, warmup = 20, compare_steps = 300;
  std::string out = "out/bench";
  bool no_compare = false, terrain = false, surface = false, no_boundary = false;
  double viscosity = 0.2;
  std::string force_name = pressure_force_name(PressureForce::Conservative);
  std::string scene_path;
  std::vector<std::string> kernels{"round"};
  app.add_option("--backends", backends, "backends to measure")->delimiter(',')->check(CLI::IsMember(backend_names()));
  app.add_option("--particles", counts, "particle counts")->delimiter(',')->check(CLI::Range(1u, 1u << 24));
  app.add_option("--steps", steps, "steps per timed repeat")->check(CLI::Range(1, 100000));
  app.add_option("--repeat", repeat, "timed repeats (the median is reported)")->check(CLI::Range(1, 1000));
  app.add_option("--warmup", warmup, "steps before timing")->check(CLI::Range(0, 100000));
  app.add_option("--out", out, "folder for bench.json and bench.md");
  app.add_option("--compare-steps", compare_steps, "CPU steps before the per-pass comparison")
      ->check(CLI::Range(0, 100000));
  app.add_flag("--no-compare", no_compare, "skip the per-pass comparison of each GPU backend with the CPU reference");
  app.add_flag("--terrain", terrain, "put a rough height-map floor under the block (adds the terrain pass)");
  app.add_flag("--no-boundary", no_boundary,
               "without boundary samples (boundary.particles off): what the walls' and terrain's samples cost");
  app.add_option("--viscosity", viscosity, "mu of the bench liquid, Pa s (0: the forces variant without the term)")
      ->check(CLI::Range(0.0, 1e6));
  app.add_flag("--surface", surface, "also time the surface extraction (the surface passes on GPU backends)");
  app.add_option("--pressure-force", force_name, "the bench liquid's fluid.pressure_force")
      ->check(
          CLI::IsMember({pressure_force_name(PressureForce::Conservative), pressure_force_name(PressureForce::Paper)}));
  app.add_option("--scene", scene_path,
                 "a scene file to measure instead of the bench block (its own particle count; --particles, "
                 "--terrain, --no-boundary, --viscosity and --pressure-force do not apply)")
      ->check(CLI::ExistingFile);
  app.add_option("--kernels", kernels, "with --surface: the surface kernels, round and / or anisotropic")
      ->delimiter(',')
      ->check(CLI::IsMember({"round", "anisotropic"}));
  CLI11_PARSE(app, argc, argv);
  const PressureForce force =
      force_name == pressure_force_name(PressureForce::Paper) ? PressureForce::Paper : PressureForce::Conservative;

  try {
    // The scenes measured: the file's, or the bench block at each count.
    std::vector<Scene> scenes;
    if (!scene_path.empty()) scenes.push_back(load_scene(scene_path));
    else
      for (auto n : counts) scenes.push_back(bench_scene(n, terrain, viscosity, force, !no_boundary));
    std::vector<Row> rows;
    for (const Scene& base : scenes)
      for (const auto& b : backends)
        for (const auto& k : surface ? kernels : std::vector<std::string>{"round"}) {
          Scene sc = base;
          sc.surface.anisotropic = k == "anisotropic";
          std::fprintf(stderr, "measuring %s on %s (%s kernels)...\n", b.c_str(), sc.name.c_str(), k.c_str());
          rows.push_back(measure(b, sc, warmup, steps, repeat, surface));
          rows.back().kernels = k;
        }

    std::ostringstream md;
    md << "ns per particle-step (each column; the median of " << repeat << " repeats of " << steps
       << " steps): the step's wall time, then each pass's GPU time (the CPU reference: its wall time)\n\n"
       << "| backend | particles | step (wall), ns |";
    for (const auto& p : rows.front().pass_ns) md << " " << p.first << " |";
    md << "\n|---|---:|---:|";
    for (std::size_t i = 0; i < rows.front().pass_ns.size(); ++i) md << "---:|";
    md << "\n";
    nlohmann::ordered_json j;
    j["steps"] = steps, j["repeat"] = repeat, j["warmup"] = warmup, j["unit"] = "ns per particle-step (median)";
    for (const auto& r : rows) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.1f", r.wall_ns);
      md << "| " << r.backend << " | " << r.particles << " | " << buf << " |";
      nlohmann::ordered_json jr{
          {"backend", r.backend}, {"device", r.device}, {"particles", r.particles}, {"step_wall_ns", r.wall_ns}};
      for (const auto& [name, ns] : r.pass_ns) {
        std::snprintf(buf, sizeof buf, "%.1f", ns);
        md << " " << buf << " |";
        jr["pass_ns"][name] = ns;
      }
      md << "\n";
      j["rows"].push_back(jr);
    }
    if (surface) {
      md << "\nSurface extraction (cell ratio " << kSurfaceCellRatio
         << "), ms per extraction (median); share: of a frame of one step and one extraction.\n\n"
            "| backend | kernels | particles | vertices | triangles | step, ms | extraction (wall), ms | share | "
            "passes (GPU), ms |\n"
            "|---|---|---:|---:|---:|---:|---:|---:|---|\n";
      for (std::size_t ri = 0; ri < rows.size(); ++ri) {
        const Row& r = rows[ri];
        char buf[200];
        std::snprintf(buf, sizeof buf, "| %s | %s | %u | %zu | %zu | %.2f | %.2f | %.1f%% |", r.backend.c_str(),
                      r.kernels.c_str(), r.particles, r.vertices, r.triangles, r.step_ms, r.surface_wall_ms,
                      100.0 * r.surface_wall_ms / (r.step_ms + r.surface_wall_ms));
        md << buf;
        nlohmann::ordered_json js{{"kernels", r.kernels},
                                  {"vertices", r.vertices},
                                  {"triangles", r.triangles},
                                  {"step_ms", r.step_ms},
                                  {"extraction_wall_ms", r.surface_wall_ms}};
        for (const auto& [name, ms] : r.surface_ms) {
          std::snprintf(buf, sizeof buf, " %s %.3f", name.c_str(), ms);
          md << buf;
          js["pass_ms"][name] = ms;
        }
        md << " |\n";
        if (r.geometry_wall_ms > 0.0) {
          js["geometry_shader_wall_ms"] = r.geometry_wall_ms, js["geometry_shader_gpu_ms"] = r.geometry_gpu_ms;
          std::snprintf(buf, sizeof buf,
                        "| %s (geometry shader) | %s | %u | | %zu | | %.2f | | GPU %.3f ms:", r.backend.c_str(),
                        r.kernels.c_str(), r.particles, r.triangles, r.geometry_wall_ms, r.geometry_gpu_ms);
          md << buf;
          for (const auto& [name, ms] : r.geometry_passes) {
            std::snprintf(buf, sizeof buf, " %s %.3f", name.c_str(), ms);
            md << buf;
            js["geometry_shader_pass_ms"][name] = ms;
          }
          md << " |\n";
        }
        j["rows"][ri]["surface"] = js;
      }
    }
    md << "\nDevices:";
    for (const auto& b : backends)
      for (const auto& r : rows)
        if (r.backend == b) {
          md << " " << b << " = " << r.device << ";";
          break;
        }
    md << "\n";

    // Each GPU backend against the CPU reference.
    std::vector<std::pair<std::string, std::string>> pairs;  // (backend, reference)
    for (const std::string& b : backends)
      if (b != "cpu") pairs.push_back({b, "cpu"});
    for (const auto& [got, ref] : no_compare ? decltype(pairs){} : pairs) {
      const std::uint32_t n = *std::min_element(counts.begin(), counts.end());
      const Scene sc = scene_path.empty() ? bench_scene(n, terrain, viscosity, force, !no_boundary) : scenes.front();
      std::fprintf(stderr, "comparing %s with %s pass by pass on %s...\n", got.c_str(), ref.c_str(), sc.name.c_str());
      md << "\n"
         << got << " against " << (ref == "cpu" ? "the CPU reference" : ref)
         << ", each pass once on the same state after " << compare_steps << " CPU steps (" << sc.name
         << "). scale: the largest |reference| value, except pressure: "
            "k rho_0 (the pressure of a 100% compression).\n\n"
            "| pass | field | max abs diff | scale | relative | mismatches |\n|---|---|---:|---:|---:|---:|\n";
      for (auto [pass, d] : compare_passes(sc, compare_steps, got, ref)) {
        if (d.field == "pressure") d.scale = sc.fluid.stiffness * sc.fluid.rest_density;
        char buf[160];
        std::snprintf(buf, sizeof buf, "| %s | %s | %.3g | %.4g | %.2g | %zu |\n", pass.c_str(), d.field.c_str(),
                      d.max_abs, d.scale, d.relative(), d.mismatches);
        md << buf;
        nlohmann::ordered_json jc{{"pass", pass},
                                  {"field", d.field},
                                  {"max_abs", d.max_abs},
                                  {"scale", d.scale},
                                  {"mismatches", d.mismatches}};
        // "comparison" is Vulkan against the CPU; the other pairs get their own key.
        if (got == "vulkan" && ref == "cpu") j["comparison"].push_back(jc);
        else j["comparison_" + got + "_vs_" + ref].push_back(jc);
      }
    }
    std::filesystem::create_directories(out);
    std::ofstream(std::filesystem::path(out) / "bench.md") << md.str();
    std::ofstream(std::filesystem::path(out) / "bench.json") << j.dump(2) << "\n";
    std::printf("%s", md.str().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fluidbench: %s\n", e.what());
    return 1;
  }
}
