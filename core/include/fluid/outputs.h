// outputs.h - what a run writes: stats.csv rows, PLY particle snapshots, summary.json.
#pragma once

#include "fluid/backend.h"
#include "fluid/terrain.h"

#include <glm/vec3.hpp>

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace fluid {

// One row of stats.csv: step,time,dt,kinetic_energy,max_speed,min_x,min_y,min_z,max_x,max_y,max_z,
// min_clearance,penetrations
struct StatsRow {
  std::uint64_t step = 0;
  double time = 0.0;
  double dt = 0.0;
  double kinetic_energy = 0.0;     // sum 1/2 m |v|^2, J
  double max_speed = 0.0;          // m/s
  glm::dvec3 min{0.0}, max{0.0};   // bounding box of the particles
  double min_clearance = 0.0;      // smallest height of a particle above the terrain (or the floor), m
  std::uint64_t penetrations = 0;  // particles below it
  std::uint64_t nan_count = 0;     // particles with a non-finite position or velocity (not a column)
};

// Statistics of a snapshot; non-finite particles are counted and left out of the other figures.
// Clearance is measured above the terrain's height map, or above the plane y = floor_y when
// `terrain` is null or empty.
StatsRow compute_stats(const Snapshot& s, double particle_mass, std::uint64_t step, double time, double dt,
                       const HeightField* terrain = nullptr, double floor_y = 0.0);

class StatsCsv {
 public:
  explicit StatsCsv(const std::string& path);  // writes the header; throws if it cannot open
  void write(const StatsRow& row);             // one line, flushed

 private:
  std::ofstream out_;
  std::string path_;
};

// Binary little-endian PLY with float properties x y z vx vy vz density pressure.
void write_ply(const std::string& path, const Snapshot& s);
// Reads back a PLY written by write_ply (used by tests and tools); throws on anything else.
Snapshot read_ply(const std::string& path);

struct RunSummary {
  std::string scene;
  std::string backend;
  std::string device;
  std::uint64_t particles = 0;  // live at the end
  std::uint64_t capacity = 0;   // the plan's particle slots (seeded + emitted)
  std::uint64_t steps = 0;
  double simulated_time = 0.0;     // s
  double wall_time = 0.0;          // s, the stepping loop including outputs
  std::vector<PassTiming> passes;  // mean ms per pass
  double max_speed = 0.0;          // over the whole run's outputs
  std::uint64_t nan_count = 0;     // at the last output
};

void write_summary_json(const std::string& path, const RunSummary& s);

}  // namespace fluid
