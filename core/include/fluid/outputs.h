// outputs.h - what a run writes: stats.csv rows, PLY particle snapshots, summary.json.
#pragma once

#include "fluid/backend.h"
#include "fluid/terrain.h"

#include <glm/vec3.hpp>

#include <cstdint>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace fluid {

// One row of stats.csv: step,time_s,dt_s,kinetic_energy_J,max_speed_m_s,min_x_m,min_y_m,min_z_m,
// max_x_m,max_y_m,max_z_m,min_clearance_m,penetrations,density_error_mean,density_error_max,
// iterations_divergence,iterations_density,dt_bound (each unit at the end of its column's name)
struct StatsRow {
  std::uint64_t step = 0;
  double time = 0.0;
  double dt = 0.0;
  double kinetic_energy = 0.0;     // sum 1/2 m |v|^2, J
  double max_speed = 0.0;          // m/s
  glm::dvec3 min{0.0}, max{0.0};   // bounding box of the particles
  double min_clearance = 0.0;      // smallest height of a particle above the terrain (or the floor), m
  std::uint64_t penetrations = 0;  // particles below it
  // The compression of the snapshot's densities (the last step's density pass): the mean over the
  // liquid of max(rho / rho_0 - 1, 0) (a particle short of neighbours at the surface counts 0, as
  // in the DFSPH solve's own error) and the largest rho / rho_0 - 1.
  double density_error_mean = 0.0, density_error_max = 0.0;
  // The last step's: each DFSPH solve's iterations (0 with WCSPH) and the bound that set its dt.
  std::uint32_t iterations_divergence = 0, iterations_density = 0, dt_bound = 0;
  std::uint64_t nan_count = 0;  // particles with a non-finite position or velocity (not a column)
};

// The particles' share in the largest cluster of them linked within `link` (m) of each other
// (finite ones; 0 for none): a liquid that holds together is one cluster, spray and blobs are
// others.
double largest_cluster_share(const std::vector<Particle>& particles, double link);

// Statistics of a snapshot; non-finite particles are counted and left out of the other figures.
// Clearance is measured above the terrain's height map, or above the plane y = floor_y when
// `terrain` is null or empty.
StatsRow compute_stats(const Snapshot& s, double particle_mass, std::uint64_t step, double time, double dt,
                       const HeightField* terrain = nullptr, double floor_y = 0.0, double rest_density = 1000.0);

// stats.csv, kept whole: every write() rewrites the file through write_file_atomically
// (atomic_file.h), so a reader, or a run killed at any moment, sees the header and complete rows
// only, never a torn last line; the file always ends with the row of a complete output. (The
// cost is the file's size per output: about 150 B a row, 150 kB at the thousandth output.)
class StatsCsv {
 public:
  // Writes the header and `rows` (a resumed run's rows so far); throws if it cannot write.
  explicit StatsCsv(const std::string& path, std::vector<StatsRow> rows = {});
  void write(const StatsRow& row);  // appends the row and rewrites the file
  const std::vector<StatsRow>& rows() const { return rows_; }

 private:
  void flush() const;
  std::string path_;
  std::vector<StatsRow> rows_;
  std::string text_;  // the rows' lines
};

// One row of stats.csv as its line ("\n"-terminated): numbers in their shortest round-trip form.
std::string stats_line(const StatsRow& row);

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
  // A resumed run (RunConfig::resume): the step of the checkpoint it went on from (summary.json's
  // "resumed_from_step"; steps, simulated_time, wall_time and pass_ms are the whole run's).
  std::optional<std::uint64_t> resumed_from_step;
  // Stopped by RunConfig::stop before its end (no summary.json written); the time of its last
  // output, whose checkpoint resumes it (-1 before any).
  bool interrupted = false;
  double last_output_time = -1.0;
  // DFSPH: each solve's iterations a step over the steps this process ran (summary.json's
  // "iterations": {"divergence": {"mean", "max"}, "density": {...}}; absent with WCSPH).
  struct Iterations {
    std::uint64_t steps = 0, divergence_sum = 0, density_sum = 0;
    std::uint32_t divergence_max = 0, density_max = 0;
    void add(const StepScalars& s);
  };
  std::optional<Iterations> iterations;
};

void write_summary_json(const std::string& path, const RunSummary& s);

// ParaView (VTK XML PolyData, written atomically like every output): version 1.0, little-endian,
// the arrays raw in one <AppendedData> block, each preceded by its byte count as a UInt64.
// Particles: Points (Float32 x 3), PointData velocity (Float32 x 3), density, pressure (Float32),
// id (UInt32), one vertex cell per particle (Verts, Int32 connectivity and offsets): 44 B a
// particle (2.9 MB at 65,536). `time` goes into FieldData TimeValue (ParaView shows it when the
// file is opened alone). Throws std::invalid_argument when density/pressure do not match.
void write_vtp_particles(const std::string& path, const Snapshot& s, double time);
// The surface: Points (Float32 x 3), PointData Normals (Float32 x 3), Polys (Int32 triangles).
void write_vtp_surface(const std::string& path, const SurfaceMesh& mesh, double time);

// A ParaView time series: <VTKFile type="Collection"> with a <DataSet timestep="T" file="F"/> per
// entry, F relative to the .pvd's folder. ParaView opens the whole run as one animated dataset.
struct PvdEntry {
  double time = 0.0;  // simulated seconds
  std::string file;   // e.g. particles_00003.vtp
};
void write_pvd(const std::string& path, const std::vector<PvdEntry>& entries);

}  // namespace fluid
