// checkpoint.cpp - the checkpoint file (checkpoint.h): explicit little-endian fields behind a
// magic, a version, the payload's size and its checksum.
#include "fluid/checkpoint.h"

#include "fluid/atomic_file.h"
#include "little_endian.h"

#include <bit>
#include <cmath>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

namespace fluid {
namespace {

constexpr char kMagic[8] = {'F', 'L', 'U', 'I', 'D', 'C', 'K', 'P'};
constexpr std::size_t kHeader = 8 + 4 + 8 + 8;

std::uint64_t fnv1a(const char* data, std::size_t n, std::uint64_t h = 14695981039346656037ull) {
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 1099511628211ull;
  }
  return h;
}

class Writer {
 public:
  void u8(std::uint8_t v) { out.push_back(static_cast<char>(v)); }
  void u32(std::uint32_t v) { le::append32(out, v); }
  void u64(std::uint64_t v) { le::append64(out, v); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void vec3(const glm::dvec3& v) { f64(v.x), f64(v.y), f64(v.z); }
  void str(const std::string& s) {
    u64(s.size());
    out += s;
  }
  void f64s(const std::vector<double>& v) {
    u64(v.size());
    for (double x : v) f64(x);
  }
  std::string out;
};

class Reader {
 public:
  Reader(const std::string& bytes, std::size_t at, const std::string& what) : b_(bytes), at_(at), what_(what) {}
  std::uint8_t u8() { return static_cast<std::uint8_t>(take(1)[0]); }
  std::uint32_t u32() { return le::load32(take(4)); }
  std::uint64_t u64() { return le::load64(take(8)); }
  double f64() { return std::bit_cast<double>(u64()); }
  glm::dvec3 vec3() {
    glm::dvec3 v;
    v.x = f64(), v.y = f64(), v.z = f64();
    return v;
  }
  // A count of elements of at least `min_bytes` each: no more than the bytes left can hold.
  std::uint64_t count(std::size_t min_bytes) {
    const std::uint64_t n = u64();
    if (n > (b_.size() - at_) / min_bytes) fail("a count of " + std::to_string(n) + " runs past the end");
    return n;
  }
  std::string str() {
    const std::uint64_t n = count(1);
    return std::string(take(n), n);
  }
  std::vector<double> f64s() {
    std::vector<double> v(count(8));
    for (double& x : v) x = f64();
    return v;
  }
  bool done() const { return at_ == b_.size(); }
  [[noreturn]] void fail(const std::string& why) const {
    throw CheckpointError("checkpoint " + what_ + " is corrupt: " + why);
  }

 private:
  const char* take(std::size_t n) {
    if (n > b_.size() - at_) fail("it ends inside a field");
    const char* p = b_.data() + at_;
    at_ += n;
    return p;
  }
  const std::string& b_;
  std::size_t at_;
  std::string what_;
};

void put_row(Writer& w, const StatsRow& r) {
  w.u64(r.step);
  w.f64(r.time), w.f64(r.dt), w.f64(r.kinetic_energy), w.f64(r.max_speed);
  w.vec3(r.min), w.vec3(r.max);
  w.f64(r.min_clearance);
  w.u64(r.penetrations), w.u64(r.nan_count);
  w.f64(r.density_error_mean), w.f64(r.density_error_max);
  w.u32(r.iterations_divergence), w.u32(r.iterations_density), w.u32(r.dt_bound), w.u32(0);
}

StatsRow get_row(Reader& r) {
  StatsRow s;
  s.step = r.u64();
  s.time = r.f64(), s.dt = r.f64(), s.kinetic_energy = r.f64(), s.max_speed = r.f64();
  s.min = r.vec3(), s.max = r.vec3();
  s.min_clearance = r.f64();
  s.penetrations = r.u64(), s.nan_count = r.u64();
  s.density_error_mean = r.f64(), s.density_error_max = r.f64();
  s.iterations_divergence = r.u32(), s.iterations_density = r.u32(), s.dt_bound = r.u32();
  r.u32();
  return s;
}

// The scene's fields that decide the simulation, in a fixed order (scene_fingerprint).
// A new field of these structs belongs here too: the sizes below catch one added on the build
// machines' ABI (x86-64 libstdc++), where they are known.
#if defined(__x86_64__) && defined(__GLIBCXX__)
static_assert(sizeof(Box) == 48 && sizeof(FluidParams) == 104 && sizeof(TimeParams) == 32 &&
                  sizeof(BoundaryParams) == 24 && sizeof(OutputParams) == 16 && sizeof(SurfaceParams) == 40 &&
                  sizeof(Emitter) == 88,
              "a scene field was added: add it to scene_fingerprint (checkpoint.cpp) and update these sizes");
#endif

void put_box(Writer& w, const Box& b) { w.vec3(b.min), w.vec3(b.max); }

}  // namespace

std::uint64_t scene_fingerprint(const Plan& plan) {
  const Scene& s = plan.scene;
  Writer w;
  w.str("fluid scene 1");
  w.str(s.name);
  put_box(w, s.domain);
  w.vec3(s.gravity);
  const FluidParams& f = s.fluid;
  for (double v : {f.rest_density, f.stiffness, f.viscosity, f.spacing, f.smoothing_ratio, f.surface_tension,
                   f.artificial_viscosity, f.density_error, f.divergence_error, f.xsph})
    w.f64(v);
  w.u8(f.clamp_negative_pressure), w.u8(static_cast<std::uint8_t>(f.pressure_force));
  w.u8(static_cast<std::uint8_t>(f.solver)), w.u32(f.min_iterations), w.u32(f.max_iterations);
  w.u64(s.blocks.size());
  for (const Box& b : s.blocks) put_box(w, b);
  w.f64(s.time.duration), w.u8(s.time.dt.has_value()), w.f64(s.time.dt.value_or(0.0)), w.f64(s.time.cfl);
  w.f64(s.collision_coefficient);
  w.u8(s.boundary.particles), w.f64(s.boundary.viscosity), w.f64(s.boundary.adhesion);
  w.f64(s.output.every), w.u8(s.output.particles), w.u8(s.output.surface);
  w.f64(s.surface.cell_ratio), w.u8(s.surface.anisotropic), w.f64(s.surface.max_stretch),
      w.f64(s.surface.centre_smoothing), w.u32(s.surface.mesh_smoothing);
  w.u64(s.emitters.size());
  for (const Emitter& e : s.emitters) {
    w.vec3(e.position), w.vec3(e.direction);
    for (double v : {e.speed, e.radius, e.rate, e.start, e.stop}) w.f64(v);
  }
  // The terrain as baked (its spec decides it; the map is what the simulation sees).
  const HeightField& t = plan.terrain;
  w.f64(t.min.x), w.f64(t.min.y), w.f64(t.max.x), w.f64(t.max.y), w.u32(t.nx), w.u32(t.nz);
  std::uint64_t h = fnv1a(w.out.data(), w.out.size());
  h = fnv1a(reinterpret_cast<const char*>(t.height.data()), t.height.size() * sizeof(float), h);
  h = fnv1a(reinterpret_cast<const char*>(t.normal.data()), t.normal.size() * sizeof(glm::vec3), h);
  return h;
}

void write_checkpoint(const std::string& path, const Checkpoint& c) {
  Writer w;
  w.str(c.scene_name), w.u64(c.scene_hash), w.str(c.backend), w.u32(c.capacity);
  w.u64(c.particles.size());
  for (const Particle& p : c.particles) w.vec3(p.position), w.vec3(p.velocity), w.u32(p.id);
  const State none;
  for_each_checkpoint_array(c, none,
                            [&](const char*, const std::vector<double>& a, const auto&, std::size_t) { w.f64s(a); });
  w.f64(c.step.max_speed), w.f64(c.step.max_accel), w.f64(c.step.dt), w.u32(c.step.n_active);
  w.f64(c.time), w.u64(c.steps);
  w.u64(c.emitted.size());
  for (std::uint64_t e : c.emitted) w.u64(e);
  w.u8(c.has_run);
  w.u64(c.output_index), w.f64(c.next_output), w.f64(c.dt), w.u8(c.last_was_output);
  w.f64(c.max_speed), w.u64(c.nan_count), w.f64(c.wall_time);
  w.u64(c.passes.size());
  for (const PassTiming& p : c.passes) w.str(p.name), w.f64(p.total_ms), w.u64(p.runs);
  w.u64(c.stats_rows.size());
  for (const StatsRow& r : c.stats_rows) put_row(w, r);

  const std::string file = checkpoint_frame(w.out);
  write_file_atomically(path,
                        [&](std::ostream& out) { out.write(file.data(), static_cast<std::streamsize>(file.size())); });
}

std::string checkpoint_frame(const std::string& payload) {
  Writer head;
  head.out.append(kMagic, sizeof kMagic);
  head.u32(kCheckpointVersion);
  head.u64(payload.size());
  head.u64(fnv1a(payload.data(), payload.size()));
  return head.out + payload;
}

Checkpoint read_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError("no checkpoint at " + path + ": " + std::strerror(errno));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw CheckpointError("cannot read the checkpoint " + path + ": " + std::strerror(errno));
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw CheckpointError(path + " is not a fluid checkpoint (no FLUIDCKP header)");
  if (bytes.size() < kHeader)
    throw CheckpointError("checkpoint " + path + " is truncated: " + std::to_string(bytes.size()) +
                          " bytes, shorter than its header");
  Reader head(bytes, sizeof kMagic, path);
  const std::uint32_t version = head.u32();
  if (version != kCheckpointVersion)
    throw CheckpointError("checkpoint " + path + " has version " + std::to_string(version) + "; this build reads " +
                          std::to_string(kCheckpointVersion));
  const std::uint64_t size = head.u64(), sum = head.u64();
  if (bytes.size() - kHeader != size)
    throw CheckpointError("checkpoint " + path + " is " +
                          (bytes.size() - kHeader < size ? std::string("truncated") : std::string("corrupt")) + ": " +
                          std::to_string(bytes.size() - kHeader) + " bytes of payload, its header says " +
                          std::to_string(size));
  if (fnv1a(bytes.data() + kHeader, size) != sum)
    throw CheckpointError("checkpoint " + path + " is corrupt: its checksum does not match its contents");

  Reader r(bytes, kHeader, path);
  Checkpoint c;
  c.scene_name = r.str(), c.scene_hash = r.u64(), c.backend = r.str(), c.capacity = r.u32();
  c.particles.resize(r.count(52));
  for (Particle& p : c.particles) p.position = r.vec3(), p.velocity = r.vec3(), p.id = r.u32();
  const State none;
  for_each_checkpoint_array(c, none,
                            [&](const char*, std::vector<double>& a, const auto&, std::size_t) { a = r.f64s(); });
  c.step.max_speed = r.f64(), c.step.max_accel = r.f64(), c.step.dt = r.f64(), c.step.n_active = r.u32();
  c.time = r.f64(), c.steps = r.u64();
  c.emitted.resize(r.count(8));
  for (std::uint64_t& e : c.emitted) e = r.u64();
  c.has_run = r.u8() != 0;
  c.output_index = r.u64(), c.next_output = r.f64(), c.dt = r.f64(), c.last_was_output = r.u8() != 0;
  c.max_speed = r.f64(), c.nan_count = r.u64(), c.wall_time = r.f64();
  c.passes.resize(r.count(24));
  for (PassTiming& p : c.passes) p.name = r.str(), p.total_ms = r.f64(), p.runs = r.u64();
  c.stats_rows.resize(r.count(8 * 16 + 4 * 4));
  for (StatsRow& row : c.stats_rows) row = get_row(r);
  if (!r.done()) r.fail("bytes are left after its last field");
  return c;
}

void check_checkpoint(const Checkpoint& c, const Plan& plan, const std::string& what) {
  const Scene& s = plan.scene;
  if (c.scene_name != s.name)
    throw CheckpointError("checkpoint " + what + " is of scene '" + c.scene_name + "', not '" + s.name + "'");
  if (c.scene_hash != scene_fingerprint(plan))
    throw CheckpointError("checkpoint " + what + " is of another version of scene '" + s.name +
                          "': its settings (or its terrain) differ from this scene file's");
  if (c.capacity != plan.n_particles)
    throw CheckpointError("checkpoint " + what + " holds a simulation of " + std::to_string(c.capacity) +
                          " particle slots (backend " + c.backend + "); this one has " +
                          std::to_string(plan.n_particles));
  const std::size_t n = c.particles.size();
  if (c.step.n_active != n || n > plan.n_particles)
    throw CheckpointError("checkpoint " + what + " is inconsistent: " + std::to_string(n) + " particles, n_active " +
                          std::to_string(c.step.n_active));
  const State none;
  for_each_checkpoint_array(c, none, [&](const char* name, const std::vector<double>& a, const auto&, std::size_t per) {
    if (!a.empty() && a.size() != n * per)
      throw CheckpointError("checkpoint " + what + " is inconsistent: " + std::to_string(n) + " particles, " +
                            std::to_string(a.size()) + " values of its " + name + " (" + std::to_string(per) +
                            " a particle)");
  });
  // Every value a step reads is a finite number, and the particles are inside the domain (a step
  // turns positions into grid cells): a file whose checksum matches can still hold a NaN.
  const auto non_finite = [&](const std::string& field, std::size_t i) {
    return CheckpointError("checkpoint " + what + " is corrupt: " + field + " of particle " + std::to_string(i) +
                           " is not a finite number");
  };
  const glm::dvec3 slack = glm::dvec3(s.fluid.spacing);  // the collision's projection lands on the walls
  for (std::size_t i = 0; i < n; ++i) {
    const Particle& p = c.particles[i];
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(p.position[a])) throw non_finite("the position", i);
      if (!std::isfinite(p.velocity[a])) throw non_finite("the velocity", i);
    }
    if (glm::any(glm::lessThan(p.position, s.domain.min - slack)) ||
        glm::any(glm::greaterThan(p.position, s.domain.max + slack)))
      throw CheckpointError("checkpoint " + what + " is corrupt: particle " + std::to_string(i) +
                            " lies outside the scene's domain");
  }
  for_each_checkpoint_array(c, none, [&](const char* name, const std::vector<double>& a, const auto&, std::size_t per) {
    for (std::size_t k = 0; k < a.size(); ++k)
      if (!std::isfinite(a[k])) throw non_finite(std::string("its ") + name, k / per);
  });
  for (const double v : {c.step.max_speed, c.step.max_accel, c.step.dt, c.time, c.next_output, c.dt, c.max_speed})
    if (!std::isfinite(v))
      throw CheckpointError("checkpoint " + what + " is corrupt: a time, step or maximum is not a finite number");
  if (!c.dfsph_warm.empty() && !plan.has_dfsph())
    throw CheckpointError("checkpoint " + what + " holds DFSPH's warm starts; the scene's solver is WCSPH");
  if (c.emitted.size() != s.emitters.size())
    throw CheckpointError("checkpoint " + what + " has the progress of " + std::to_string(c.emitted.size()) +
                          " emitters; the scene has " + std::to_string(s.emitters.size()));
  if (c.has_run && c.stats_rows.size() != c.output_index)
    throw CheckpointError("checkpoint " + what + " is inconsistent: " + std::to_string(c.stats_rows.size()) +
                          " stats rows before output " + std::to_string(c.output_index));
}

State checkpoint_state(const Checkpoint& c, const Plan& plan) {
  State s = initial_state(c.particles);
  s.step = c.step;
  s.step.n_active = static_cast<std::uint32_t>(c.particles.size());
  for_each_checkpoint_array(
      c, s, [&](const char*, const std::vector<double>& from, std::vector<double>& to, std::size_t per) {
        if (!from.empty()) (to = from).resize(std::size_t{plan.n_particles} * per, 0.0);
      });
  return s;
}

}  // namespace fluid
