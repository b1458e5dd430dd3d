// scene.cpp - parses and validates scene files (JSON, SI units).
#include "fluid/scene.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <set>
#include <string_view>
#include <utility>
#include <vector>

namespace fluid {
namespace {

using json = nlohmann::json;

constexpr double kMaxStiffness = 1e9;

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string vec(const glm::dvec3& v) {
  return "[" + num(v.x) + ", " + num(v.y) + ", " + num(v.z) + "]";
}

// A JSON value as it appears in the file, shortened for messages.
std::string shown(const json& j) {
  std::string s = j.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

const char* type_name(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::binary: return "binary data";
    case json::value_t::discarded: return "nothing";
    default: return "a number";
  }
}

// "a string \"0.02\"": what was found instead, for type errors.
std::string got(const json& j) {
  return std::string(type_name(j)) + (j.is_null() ? "" : " " + shown(j));
}

std::string join(std::initializer_list<std::string_view> names) {
  std::string out;
  for (auto n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

// Every message starts with the source and the field's JSON path.
class Ctx {
 public:
  explicit Ctx(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw SceneError(source_ + ": " + (field.empty() ? std::string() : field + ": ") + what);
  }

 private:
  std::string source_;
};

std::string child(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

const json& require_object(const Ctx& c, const json& j, const std::string& path) {
  if (!j.is_object()) c.fail(path.empty() ? "(top level)" : path, "expected an object, got " + got(j));
  return j;
}

// Rejects keys that are not in `allowed`.
void check_keys(const Ctx& c, const json& obj, const std::string& path,
                std::initializer_list<std::string_view> allowed) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (std::find(allowed.begin(), allowed.end(), it.key()) == allowed.end()) {
      c.fail(child(path, it.key()), "unknown field; allowed fields" +
                                        (path.empty() ? std::string(" at the top level") : " of '" + path + "'") +
                                        ": " + join(allowed));
    }
  }
}

const json* find(const json& obj, std::string_view key) {
  auto it = obj.find(std::string(key));
  return it == obj.end() ? nullptr : &*it;
}

const json& require(const Ctx& c, const json& obj, const std::string& path, std::string_view key,
                    const std::string& expected) {
  const json* v = find(obj, key);
  if (!v) c.fail(child(path, key), "missing required field (" + expected + ")");
  return *v;
}

double get_number(const Ctx& c, const json& j, const std::string& path) {
  if (!j.is_number()) c.fail(path, "expected a number, got " + got(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) c.fail(path, "value " + shown(j) + " is not a finite number");
  return v;
}

glm::dvec3 get_vec3(const Ctx& c, const json& j, const std::string& path) {
  if (!j.is_array()) c.fail(path, "expected an array of 3 numbers [x, y, z], got " + got(j));
  if (j.size() != 3) c.fail(path, "expected an array of 3 numbers [x, y, z], got " + std::to_string(j.size()) + " elements " + shown(j));
  glm::dvec3 v;
  for (int a = 0; a < 3; ++a) v[a] = get_number(c, j[static_cast<std::size_t>(a)], path + "[" + std::to_string(a) + "]");
  return v;
}

void opt_number(const Ctx& c, const json& obj, const std::string& path, std::string_view key, double& out) {
  if (const json* v = find(obj, key)) out = get_number(c, *v, child(path, key));
}

void opt_bool(const Ctx& c, const json& obj, const std::string& path, std::string_view key, bool& out) {
  if (const json* v = find(obj, key)) {
    if (!v->is_boolean()) c.fail(child(path, key), "expected true or false, got " + got(*v));
    out = v->get<bool>();
  }
}

Box parse_box(const Ctx& c, const json& j, const std::string& path) {
  require_object(c, j, path);
  check_keys(c, j, path, {"min", "max"});
  Box b;
  b.min = get_vec3(c, require(c, j, path, "min", "[x, y, z], m"), child(path, "min"));
  b.max = get_vec3(c, require(c, j, path, "max", "[x, y, z], m"), child(path, "max"));
  return b;
}

// nlohmann keeps the last of duplicate keys silently; a scene file with one is a mistake.
// Tracks the JSON path of the parse so the message names the field.
class DuplicateKeyCheck {
 public:
  explicit DuplicateKeyCheck(const Ctx& c) : c_(c) {}

  bool operator()(int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start: push(false); break;
      case json::parse_event_t::array_start: push(true); break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!frames_.empty()) frames_.pop_back();
        element_done();
        break;
      case json::parse_event_t::key: {
        Frame& f = frames_.back();
        f.key = parsed.get<std::string>();
        if (!f.keys.insert(f.key).second) c_.fail(path(), "field given twice in the same object");
        break;
      }
      case json::parse_event_t::value: element_done(); break;
    }
    return true;
  }

 private:
  struct Frame {
    bool array = false;
    std::size_t index = 0;
    std::string key;
    std::set<std::string> keys;
  };

  void push(bool array) {
    Frame f;
    f.array = array;
    frames_.push_back(std::move(f));
  }

  void element_done() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
  }

  std::string path() const {
    std::string p;
    for (const Frame& f : frames_) p = f.array ? p + "[" + std::to_string(f.index) + "]" : child(p, f.key);
    return p;
  }

  const Ctx& c_;
  std::vector<Frame> frames_;
};

void validate_in(const Scene& s, const Ctx& c) {
  auto finite3 = [&](const glm::dvec3& v, const std::string& path) {
    for (int a = 0; a < 3; ++a)
      if (!std::isfinite(v[a])) c.fail(path, "value " + vec(v) + " is not finite");
  };
  static const char* const axis[3] = {"x", "y", "z"};

  finite3(s.domain.min, "domain.min");
  finite3(s.domain.max, "domain.max");
  for (int a = 0; a < 3; ++a)
    if (!(s.domain.max[a] > s.domain.min[a]))
      c.fail("domain", std::string("max must exceed min on every axis; on ") + axis[a] + ": min " +
                           num(s.domain.min[a]) + ", max " + num(s.domain.max[a]));
  finite3(s.gravity, "gravity");

  auto in_range = [&](double v, const std::string& path, bool ok, const std::string& allowed) {
    if (!std::isfinite(v)) c.fail(path, "value " + num(v) + " is not finite; allowed: " + allowed);
    if (!ok) c.fail(path, "value " + num(v) + " is out of range; allowed: " + allowed);
  };
  const FluidParams& f = s.fluid;
  in_range(f.rest_density, "fluid.rest_density", f.rest_density > 0, "> 0 (kg/m^3)");
  in_range(f.stiffness, "fluid.stiffness", f.stiffness > 0 && f.stiffness <= kMaxStiffness,
           "> 0 and <= " + num(kMaxStiffness) + " (m^2/s^2)");
  in_range(f.viscosity, "fluid.viscosity", f.viscosity >= 0, ">= 0 (Pa s)");
  in_range(f.spacing, "fluid.spacing", f.spacing > 0, "> 0 (m)");
  in_range(f.smoothing_ratio, "fluid.smoothing_ratio",
           f.smoothing_ratio >= SceneLimits::min_smoothing_ratio && f.smoothing_ratio <= SceneLimits::max_smoothing_ratio,
           "[" + num(SceneLimits::min_smoothing_ratio) + ", " + num(SceneLimits::max_smoothing_ratio) + "]");

  in_range(s.time.duration, "time.duration", s.time.duration > 0, "> 0 (s)");
  if (s.time.dt) in_range(*s.time.dt, "time.dt", *s.time.dt > 0, "> 0 (s)");
  in_range(s.time.cfl, "time.cfl", s.time.cfl >= SceneLimits::min_cfl && s.time.cfl <= SceneLimits::max_cfl,
           "[" + num(SceneLimits::min_cfl) + ", " + num(SceneLimits::max_cfl) + "]");
  in_range(s.collision_coefficient, "collision.coefficient",
           s.collision_coefficient >= 1.0 && s.collision_coefficient <= 2.0, "[1, 2]");
  in_range(s.output.every, "output.every", s.output.every > 0, "> 0 (s)");
  // Bounds on the work a scene asks for, so that a typo cannot turn into a run that never ends.
  in_range(s.output.every, "output.every", s.output.every >= 1e-6 * s.time.duration,
           ">= 1e-6 x time.duration (at most a million outputs)");
  if (s.time.dt)
    in_range(*s.time.dt, "time.dt", *s.time.dt >= 1e-9 * s.time.duration,
             ">= 1e-9 x time.duration (at most a billion steps)");
  // The name becomes the default output folder out/<name>: a plain folder name only.
  if (s.name.empty() || s.name == "." || s.name == ".." ||
      s.name.find_first_of("/\\") != std::string::npos ||
      std::any_of(s.name.begin(), s.name.end(), [](char ch) { return static_cast<unsigned char>(ch) < 0x20; }))
    c.fail("name", "'" + s.name + "' is not allowed; a name is a plain folder name (no '/', '\\', '.' or '..')");

  if (s.blocks.empty())
    c.fail("blocks", "the scene has no particles: 'blocks' must list at least one box {\"min\": [..], \"max\": [..]}");

  const double sp = f.spacing;
  double total = 0.0;
  for (std::size_t i = 0; i < s.blocks.size(); ++i) {
    const Box& b = s.blocks[i];
    const std::string path = "blocks[" + std::to_string(i) + "]";
    finite3(b.min, path + ".min");
    finite3(b.max, path + ".max");
    double count = 1.0;
    for (int a = 0; a < 3; ++a) {
      if (!(b.max[a] > b.min[a]))
        c.fail(path, std::string("max must exceed min on every axis; on ") + axis[a] + ": min " + num(b.min[a]) +
                         ", max " + num(b.max[a]));
      if (b.min[a] < s.domain.min[a] || b.max[a] > s.domain.max[a])
        c.fail(path, "box " + vec(b.min) + " - " + vec(b.max) + " is outside the domain " + vec(s.domain.min) +
                         " - " + vec(s.domain.max) + " on " + axis[a]);
      // Same lattice count as seed_particles.
      const double n = std::floor((b.max[a] - b.min[a]) / sp + 1e-9);
      if (n < 1.0)
        c.fail(path, std::string("holds no particles: its extent on ") + axis[a] + " (" + num(b.max[a] - b.min[a]) +
                         ") is less than fluid.spacing (" + num(sp) + "); every axis must be at least one spacing wide");
      count *= n;
    }
    total += count;
  }
  for (std::size_t i = 0; i < s.blocks.size(); ++i)
    for (std::size_t j = i + 1; j < s.blocks.size(); ++j) {
      const Box &p = s.blocks[i], &q = s.blocks[j];
      bool overlap = true;  // touching faces are allowed
      for (int a = 0; a < 3; ++a) overlap = overlap && p.min[a] < q.max[a] && q.min[a] < p.max[a];
      if (overlap)
        c.fail("blocks", "blocks[" + std::to_string(i) + "] and blocks[" + std::to_string(j) +
                             "] overlap; blocks must not overlap (touching faces are allowed)");
    }
  if (total > static_cast<double>(SceneLimits::max_particles))
    c.fail("blocks", "the blocks hold " + num(total) + " particles at fluid.spacing " + num(sp) + "; at most " +
                         std::to_string(SceneLimits::max_particles) + " are allowed (increase fluid.spacing or shrink blocks)");

  const double h = s.h();
  double cells = 1.0;
  for (int a = 0; a < 3; ++a) cells *= std::max(1.0, std::floor((s.domain.max[a] - s.domain.min[a]) / h));
  if (cells > static_cast<double>(SceneLimits::max_cells))
    c.fail("domain", "the grid has " + num(cells) + " cells of size h = fluid.smoothing_ratio * fluid.spacing = " +
                         num(h) + "; at most " + std::to_string(SceneLimits::max_cells) +
                         " are allowed (shrink the domain or increase fluid.spacing)");
}

Scene parse_in(const std::string& text, const std::string& source, const std::string& default_name) {
  const Ctx c(source);
  json root;
  try {
    DuplicateKeyCheck check(c);
    root = json::parse(text, [&](int depth, json::parse_event_t ev, json& parsed) { return check(depth, ev, parsed); });
  } catch (const json::exception& e) {
    c.fail("", std::string("invalid JSON: ") + e.what());
  }
  require_object(c, root, "");
  check_keys(c, root, "", {"name", "description", "domain", "gravity", "fluid", "blocks", "time", "collision", "output"});

  Scene s;
  s.name = default_name;
  if (const json* v = find(root, "name")) {
    if (!v->is_string() || v->get<std::string>().empty())
      c.fail("name", "expected a non-empty string, got " + got(*v));
    s.name = v->get<std::string>();
  }
  if (const json* v = find(root, "description"))
    if (!v->is_string()) c.fail("description", "expected a string, got " + got(*v));

  s.domain = parse_box(c, require(c, root, "", "domain", "{\"min\": [x, y, z], \"max\": [x, y, z]}"), "domain");
  if (const json* v = find(root, "gravity")) s.gravity = get_vec3(c, *v, "gravity");

  {
    const json& f = require_object(c, require(c, root, "", "fluid", "an object"), "fluid");
    check_keys(c, f, "fluid",
               {"rest_density", "stiffness", "viscosity", "spacing", "smoothing_ratio", "clamp_negative_pressure"});
    opt_number(c, f, "fluid", "rest_density", s.fluid.rest_density);
    opt_number(c, f, "fluid", "stiffness", s.fluid.stiffness);
    opt_number(c, f, "fluid", "viscosity", s.fluid.viscosity);
    opt_number(c, f, "fluid", "spacing", s.fluid.spacing);
    opt_number(c, f, "fluid", "smoothing_ratio", s.fluid.smoothing_ratio);
    opt_bool(c, f, "fluid", "clamp_negative_pressure", s.fluid.clamp_negative_pressure);
  }

  {
    const json& b = require(c, root, "", "blocks", "an array of boxes");
    if (!b.is_array()) c.fail("blocks", "expected an array of boxes, got " + got(b));
    for (std::size_t i = 0; i < b.size(); ++i) s.blocks.push_back(parse_box(c, b[i], "blocks[" + std::to_string(i) + "]"));
  }

  {
    const json& t = require_object(c, require(c, root, "", "time", "an object"), "time");
    check_keys(c, t, "time", {"duration", "dt", "cfl"});
    s.time.duration = get_number(c, require(c, t, "time", "duration", "a number > 0, s"), "time.duration");
    const json* dt = find(t, "dt");
    const json* cfl = find(t, "cfl");
    if (dt && cfl)
      c.fail("time", "'time.dt' (fixed step) and 'time.cfl' (adaptive step) are mutually exclusive; give at most one");
    if (dt) s.time.dt = get_number(c, *dt, "time.dt");
    if (cfl) s.time.cfl = get_number(c, *cfl, "time.cfl");
  }

  if (const json* v = find(root, "collision")) {
    require_object(c, *v, "collision");
    check_keys(c, *v, "collision", {"coefficient", "wall_pressure"});
    opt_number(c, *v, "collision", "coefficient", s.collision_coefficient);
    opt_bool(c, *v, "collision", "wall_pressure", s.wall_pressure);
  }

  if (const json* v = find(root, "output")) {
    require_object(c, *v, "output");
    check_keys(c, *v, "output", {"every", "particles"});
    opt_number(c, *v, "output", "every", s.output.every);
    opt_bool(c, *v, "output", "particles", s.output.particles);
  }

  validate_in(s, c);
  return s;
}

}  // namespace

Scene parse_scene(const std::string& json_text, const std::string& source) {
  return parse_in(json_text, source, source);
}

Scene load_scene(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw SceneError(path + ": cannot read scene file: is a directory");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw SceneError(path + ": cannot open scene file: " + std::strerror(errno));
  std::string text;
  char buf[65536];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  const bool failed = std::ferror(f) != 0;
  const int err = errno;
  std::fclose(f);
  if (failed) throw SceneError(path + ": cannot read scene file: " + std::strerror(err));
  return parse_in(text, path, fs::path(path).stem().string());
}

void validate_scene(const Scene& scene) {
  validate_in(scene, Ctx(scene.name.empty() ? "scene" : scene.name));
}

}  // namespace fluid
