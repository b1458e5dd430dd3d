// outputs.cpp - stats.csv rows, PLY particle snapshots and summary.json.
#include "fluid/outputs.h"

#include "fluid/atomic_file.h"
#include "little_endian.h"
#include "reference/particle_cells.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <system_error>
#include <unordered_map>

namespace fluid {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kPlyFloats = 8;  // x y z vx vy vz density pressure
constexpr std::size_t kPlyRecord = kPlyFloats * 4;
constexpr std::array<const char*, kPlyFloats> kPlyProps = {"x", "y", "z", "vx", "vy", "vz", "density", "pressure"};
static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559, "PLY floats are IEEE-754 binary32");

// Shortest text that parses back to the same double.
void append_number(std::string& out, double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void append_number(std::string& out, std::uint64_t v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

// Byte order is explicit so the file is little-endian whatever the host.
void put_le(char* dst, float f) { le::store32(dst, std::bit_cast<std::uint32_t>(f)); }
float get_le(const char* src) { return std::bit_cast<float>(le::load32(src)); }

bool finite3(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace

double largest_cluster_share(const std::vector<Particle>& ps, double link) {
  // Cells of `link`: particles linked to one lie in the 27 cells around its own.
  const ParticleCells cells(ps, link);
  if (cells.held() == 0) return 0.0;
  UnionFind sets(ps.size());
  const double link2 = link * link;
  for (std::uint32_t i = 0; i < ps.size(); ++i) {
    if (!cells.holds(i)) continue;
    cells.for_near(ps[i].position, [&](std::uint32_t j) {
      const glm::dvec3 d = ps[i].position - ps[j].position;
      if (j > i && glm::dot(d, d) <= link2) sets.join(i, j);
    });
  }
  std::unordered_map<std::uint32_t, std::size_t> size;
  std::size_t largest = 0;
  for (std::uint32_t i = 0; i < ps.size(); ++i)
    if (cells.holds(i)) largest = std::max(largest, ++size[sets.find(i)]);
  return double(largest) / double(cells.held());
}

StatsRow compute_stats(const Snapshot& s, double particle_mass, std::uint64_t step, double time, double dt,
                       const HeightField* terrain, double floor_y, double rest_density) {
  const bool map = terrain && !terrain->empty();
  double min_clearance = INFINITY;
  StatsRow r;
  r.step = step;
  r.time = time;
  r.dt = dt;
  bool any = false;
  glm::dvec3 lo(0.0), hi(0.0);
  double ke = 0.0, vmax2 = 0.0;
  for (const Particle& p : s.particles) {
    if (!finite3(p.position) || !finite3(p.velocity)) {
      ++r.nan_count;
      continue;
    }
    const double v2 = p.velocity.x * p.velocity.x + p.velocity.y * p.velocity.y + p.velocity.z * p.velocity.z;
    ke += 0.5 * particle_mass * v2;
    vmax2 = std::max(vmax2, v2);
    const double ground = map ? sample_height(*terrain, p.position.x, p.position.z) : floor_y;
    min_clearance = std::min(min_clearance, p.position.y - ground);
    r.penetrations += p.position.y < ground;
    if (!any) {
      lo = hi = p.position;
      any = true;
    } else {
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], p.position[a]);
        hi[a] = std::max(hi[a], p.position[a]);
      }
    }
  }
  r.kinetic_energy = ke;
  r.max_speed = std::sqrt(vmax2);
  r.min = lo;
  r.max = hi;
  r.min_clearance = any ? min_clearance : 0.0;
  double compression = 0.0, worst = -INFINITY;
  std::size_t counted = 0;
  for (double rho : s.density) {
    if (!std::isfinite(rho)) continue;
    const double e = rho / rest_density - 1.0;
    compression += std::max(e, 0.0), worst = std::max(worst, e), ++counted;
  }
  r.density_error_mean = counted ? compression / static_cast<double>(counted) : 0.0;
  r.density_error_max = counted ? worst : 0.0;
  r.iterations_divergence = s.step.iterations_divergence;
  r.iterations_density = s.step.iterations_density;
  r.dt_bound = s.step.dt_bound;
  return r;
}

// Each column's unit is the end of its name (s, J, m/s as m_s, m); the others are counts, the
// density errors are ratios (rho / rho_0 - 1), dt_bound a name.
const char* const kStatsHeader =
    "step,time_s,dt_s,kinetic_energy_J,max_speed_m_s,min_x_m,min_y_m,min_z_m,max_x_m,max_y_m,max_z_m,"
    "min_clearance_m,penetrations,density_error_mean,density_error_max,iterations_divergence,iterations_density,"
    "dt_bound\n";

std::string stats_line(const StatsRow& row) {
  std::string line;
  append_number(line, row.step);
  for (double v : {row.time, row.dt, row.kinetic_energy, row.max_speed, row.min.x, row.min.y, row.min.z, row.max.x,
                   row.max.y, row.max.z, row.min_clearance}) {
    line += ',';
    append_number(line, v);
  }
  line += ',';
  append_number(line, row.penetrations);
  for (double v : {row.density_error_mean, row.density_error_max}) {
    line += ',';
    append_number(line, v);
  }
  for (std::uint32_t v : {row.iterations_divergence, row.iterations_density}) {
    line += ',';
    append_number(line, std::uint64_t{v});
  }
  line += ',';
  line += row.step == 0 ? "-" : dt_bound_name(row.dt_bound);
  line += '\n';
  return line;
}

StatsCsv::StatsCsv(const std::string& path, std::vector<StatsRow> rows) : path_(path), rows_(std::move(rows)) {
  for (const StatsRow& r : rows_) text_ += stats_line(r);
  flush();
}

void StatsCsv::write(const StatsRow& row) {
  rows_.push_back(row);
  text_ += stats_line(row);
  flush();
}

void StatsCsv::flush() const {
  write_file_atomically(path_, [&](std::ostream& out) {
    out << kStatsHeader;
    out.write(text_.data(), static_cast<std::streamsize>(text_.size()));
  });
}

void write_ply(const std::string& path, const Snapshot& s) {
  const std::size_t n = s.particles.size();
  const bool has_density = !s.density.empty(), has_pressure = !s.pressure.empty();
  if ((has_density && s.density.size() != n) || (has_pressure && s.pressure.size() != n))
    throw std::invalid_argument("write_ply " + path + ": density/pressure arrays do not match the " +
                                std::to_string(n) + " particles");
  std::string header = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(n) + "\n";
  for (const char* p : kPlyProps) header += std::string("property float ") + p + "\n";
  header += "end_header\n";

  write_file_atomically(path, [&](std::ostream& out) {
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    constexpr std::size_t kChunk = 4096;  // records per write
    std::vector<char> buf(kChunk * kPlyRecord);
    for (std::size_t begin = 0; begin < n && out; begin += kChunk) {
      const std::size_t end = std::min(n, begin + kChunk);
      char* dst = buf.data();
      for (std::size_t i = begin; i < end; ++i) {
        const Particle& p = s.particles[i];
        const double v[kPlyFloats] = {p.position.x,
                                      p.position.y,
                                      p.position.z,
                                      p.velocity.x,
                                      p.velocity.y,
                                      p.velocity.z,
                                      has_density ? s.density[i] : 0.0,
                                      has_pressure ? s.pressure[i] : 0.0};
        for (double x : v) {
          put_le(dst, static_cast<float>(x));
          dst += 4;
        }
      }
      out.write(buf.data(), static_cast<std::streamsize>((end - begin) * kPlyRecord));
    }
  });
}

Snapshot read_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("read_ply: cannot open " + path + ": " + std::strerror(errno));
  const auto fail = [&](const std::string& what) -> std::runtime_error {
    return std::runtime_error("read_ply: " + path + ": " + what);
  };

  // Header: the exact lines write_ply emits; comment lines are tolerated.
  std::vector<std::string> expected = {"ply", "format binary_little_endian 1.0", "element vertex"};
  for (const char* p : kPlyProps) expected.push_back(std::string("property float ") + p);
  expected.push_back("end_header");

  std::uint64_t n = 0;
  std::size_t want = 0, line_no = 0;
  std::string line;
  while (want < expected.size()) {
    if (!std::getline(in, line)) throw fail("truncated header (expected '" + expected[want] + "')");
    ++line_no;
    if (line_no > 256 || line.size() > 1024) throw fail("not a PLY header (too long)");
    if (want > 0 && line.rfind("comment", 0) == 0) continue;
    const std::string& exp = expected[want];
    const std::string at = "header line " + std::to_string(line_no) + ": expected '" + exp + "', got '" + line + "'";
    if (exp == "element vertex") {
      if (line.rfind("element vertex ", 0) != 0) throw fail(at);
      const char* b = line.data() + 15;
      const char* e = line.data() + line.size();
      const auto r = std::from_chars(b, e, n);
      if (b == e || r.ec != std::errc() || r.ptr != e) throw fail(at + " (bad vertex count)");
    } else if (line != exp) {
      throw fail(at);
    }
    ++want;
  }

  const std::streamoff header_size = in.tellg();
  std::error_code ec;
  const std::uintmax_t file_size = fs::file_size(path, ec);
  if (ec || header_size < 0) throw fail("cannot determine the file size");
  const std::uintmax_t body = file_size - static_cast<std::uintmax_t>(header_size);
  if (n > body / kPlyRecord || body != n * kPlyRecord)
    throw fail("body has " + std::to_string(body) + " bytes, expected " + std::to_string(n) + " vertices * " +
               std::to_string(kPlyRecord) + " bytes");

  Snapshot s;
  s.particles.resize(n);
  s.density.resize(n);
  s.pressure.resize(n);
  constexpr std::size_t kChunk = 4096;
  std::vector<char> buf(kChunk * kPlyRecord);
  for (std::size_t begin = 0; begin < n; begin += kChunk) {
    const std::size_t end = std::min<std::size_t>(n, begin + kChunk);
    in.read(buf.data(), static_cast<std::streamsize>((end - begin) * kPlyRecord));
    if (!in) throw fail("truncated vertex data");
    const char* src = buf.data();
    for (std::size_t i = begin; i < end; ++i, src += kPlyRecord) {
      Particle& p = s.particles[i];
      p.id = static_cast<std::uint32_t>(i);
      p.position = {get_le(src), get_le(src + 4), get_le(src + 8)};
      p.velocity = {get_le(src + 12), get_le(src + 16), get_le(src + 20)};
      s.density[i] = get_le(src + 24);
      s.pressure[i] = get_le(src + 28);
    }
  }
  return s;
}

void RunSummary::Iterations::add(const StepScalars& s) {
  ++steps;
  divergence_sum += s.iterations_divergence, density_sum += s.iterations_density;
  divergence_max = std::max(divergence_max, s.iterations_divergence);
  density_max = std::max(density_max, s.iterations_density);
}

void write_summary_json(const std::string& path, const RunSummary& s) {
  nlohmann::ordered_json j;
  j["scene"] = s.scene;
  j["backend"] = s.backend;
  j["device"] = s.device;
  j["particles"] = s.particles;
  j["steps"] = s.steps;
  j["simulated_time_s"] = s.simulated_time;
  j["wall_time_s"] = s.wall_time;
  const double work = static_cast<double>(s.particles) * static_cast<double>(s.steps);
  j["ns_per_particle_step"] = work > 0 ? s.wall_time / work * 1e9 : 0.0;
  nlohmann::ordered_json passes = nlohmann::ordered_json::object();
  for (const PassTiming& p : s.passes)
    if (p.runs > 0) passes[p.name] = p.mean_ms();  // passes the run never ran (e.g. no surface output) left out
  j["pass_ms"] = std::move(passes);
  j["max_speed"] = s.max_speed;
  j["nan_count"] = s.nan_count;
  j["capacity"] = s.capacity;
  if (s.resumed_from_step) j["resumed_from_step"] = *s.resumed_from_step;
  if (s.iterations && s.iterations->steps > 0) {
    const auto n = static_cast<double>(s.iterations->steps);
    j["iterations"] = {
        {"divergence", {{"mean", s.iterations->divergence_sum / n}, {"max", s.iterations->divergence_max}}},
        {"density", {{"mean", s.iterations->density_sum / n}, {"max", s.iterations->density_max}}}};
  }
  const std::string text = j.dump(2) + "\n";
  write_file_atomically(path, text);
}

}  // namespace fluid
