// scene_read.cpp - reads scene files: JSON text to a Scene (SI units), with the file's own checks
// (known keys only, no key twice, every value of its type, required fields present, exclusive
// fields alone), then the ranges and consistency checks of scene_validate.cpp.
#include "fluid/scene.h"

#include "scene_check.h"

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
using scene_check::Ctx;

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
std::string got(const json& j) { return std::string(type_name(j)) + (j.is_null() ? "" : " " + shown(j)); }

std::string join(std::initializer_list<std::string_view> names) {
  std::string out;
  for (auto n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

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
  if (j.size() != 3)
    c.fail(path, "expected an array of 3 numbers [x, y, z], got " + std::to_string(j.size()) + " elements " + shown(j));
  glm::dvec3 v;
  for (int a = 0; a < 3; ++a)
    v[a] = get_number(c, j[static_cast<std::size_t>(a)], path + "[" + std::to_string(a) + "]");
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

// --- terrain and emitters ---

glm::dvec2 get_vec2(const Ctx& c, const json& j, const std::string& path) {
  if (!j.is_array()) c.fail(path, "expected an array of 2 numbers [x, z], got " + got(j));
  if (j.size() != 2)
    c.fail(path, "expected an array of 2 numbers [x, z], got " + std::to_string(j.size()) + " elements " + shown(j));
  return {get_number(c, j[0], path + "[0]"), get_number(c, j[1], path + "[1]")};
}

std::uint64_t get_integer(const Ctx& c, const json& j, const std::string& path, std::uint64_t lo, std::uint64_t hi) {
  const std::string allowed = "allowed: integers in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!j.is_number_integer()) c.fail(path, "expected an integer, got " + got(j) + "; " + allowed);
  if (j.is_number_unsigned() ? j.get<std::uint64_t>() < lo || j.get<std::uint64_t>() > hi
                             : j.get<std::int64_t>() < static_cast<std::int64_t>(lo) ||
                                   j.get<std::int64_t>() > static_cast<std::int64_t>(hi))
    c.fail(path, "value " + shown(j) + " is out of range; " + allowed);
  return j.is_number_unsigned() ? j.get<std::uint64_t>() : static_cast<std::uint64_t>(j.get<std::int64_t>());
}

std::string get_string(const Ctx& c, const json& j, const std::string& path) {
  if (!j.is_string() || j.get<std::string>().empty()) c.fail(path, "expected a non-empty string, got " + got(j));
  return j.get<std::string>();
}

// A relative terrain file is relative to the scene file's folder; for a source without a folder
// (JSON text), the current directory.
std::string resolve_path(const std::string& file, const std::string& source) {
  namespace fs = std::filesystem;
  fs::path p(file);
  if (p.is_relative()) p = fs::path(source).parent_path() / p;
  std::error_code ec;
  const fs::path abs = fs::absolute(p, ec);
  return (ec ? p : abs).lexically_normal().string();
}

constexpr std::pair<std::string_view, ShapeType> kShapeTypes[] = {
    {"plane", ShapeType::Plane},   {"slope", ShapeType::Slope},   {"step", ShapeType::Step},  {"pit", ShapeType::Pit},
    {"ridges", ShapeType::Ridges}, {"spikes", ShapeType::Spikes}, {"noise", ShapeType::Noise}};

TerrainShape parse_shape(const Ctx& c, const json& j, const std::string& path) {
  require_object(c, j, path);
  const json& type = require(c, j, path, "type", "plane, slope, step, pit, ridges, spikes or noise");
  TerrainShape s;
  bool known = false;
  for (const auto& [name, t] : kShapeTypes)
    if (type.is_string() && type.get<std::string>() == name) {
      s.type = t;
      known = true;
    }
  if (!known)
    c.fail(child(path, "type"),
           "unknown shape type " + shown(type) + "; allowed: plane, slope, step, pit, ridges, spikes, noise");
  const auto req = [&](std::string_view key, const std::string& expected) {
    return get_number(c, require(c, j, path, key, expected), child(path, key));
  };
  const auto point = [&] {
    if (const json* v = find(j, "point")) s.point = get_vec2(c, *v, child(path, "point"));
  };
  const auto direction = [&] {
    if (const json* v = find(j, "direction")) s.direction = get_vec2(c, *v, child(path, "direction"));
  };
  // Point and direction default to [0, 0] and [1, 0]; the sizes of a shape are required.
  switch (s.type) {
    case ShapeType::Plane:
      check_keys(c, j, path, {"type", "height"});
      s.height = req("height", "a number, m");
      break;
    case ShapeType::Slope:
      check_keys(c, j, path, {"type", "angle_deg", "point", "direction"});
      s.angle_deg = req("angle_deg", "degrees in [0, 89.9]");
      point();
      direction();
      break;
    case ShapeType::Step:
      check_keys(c, j, path, {"type", "height", "point", "direction"});
      s.height = req("height", "a number, m");
      point();
      direction();
      break;
    case ShapeType::Pit:
      check_keys(c, j, path, {"type", "point", "radius", "depth"});
      s.radius = req("radius", "a number > 0, m");
      s.depth = req("depth", "a number > 0, m");
      point();
      break;
    case ShapeType::Ridges:
      check_keys(c, j, path, {"type", "direction", "wavelength", "amplitude"});
      s.wavelength = req("wavelength", "a number > 0, m");
      s.amplitude = req("amplitude", "a number, m");
      direction();
      break;
    case ShapeType::Spikes:
      check_keys(c, j, path, {"type", "point", "spacing", "radius", "height"});
      s.spacing = req("spacing", "a number > 0, m");
      s.radius = req("radius", "a number > 0, m");
      s.height = req("height", "a number, m");
      point();
      break;
    case ShapeType::Noise:
      check_keys(c, j, path, {"type", "wavelength", "amplitude", "seed"});
      s.wavelength = req("wavelength", "a number > 0, m");
      s.amplitude = req("amplitude", "a number, m");
      if (const json* v = find(j, "seed"))
        s.seed = static_cast<std::uint32_t>(get_integer(c, *v, child(path, "seed"), 0, 0xFFFFFFFFu));
      break;
  }
  return s;
}

TerrainSpec parse_terrain(const Ctx& c, const json& j, const Box& domain, const std::string& source) {
  require_object(c, j, "terrain");
  check_keys(c, j, "terrain", {"min", "max", "resolution", "shapes", "png", "mesh"});
  TerrainSpec t;
  t.min = {domain.min.x, domain.min.z};
  t.max = {domain.max.x, domain.max.z};
  if (const json* v = find(j, "min")) t.min = get_vec2(c, *v, "terrain.min");
  if (const json* v = find(j, "max")) t.max = get_vec2(c, *v, "terrain.max");
  const std::uint64_t max_res = SceneLimits::max_terrain_resolution;
  if (const json* v = find(j, "resolution")) {
    if (!v->is_array() || v->size() != 2)
      c.fail("terrain.resolution", "expected an array of 2 integers [nx, nz], got " + got(*v));
    t.resolution.x = static_cast<std::uint32_t>(get_integer(c, (*v)[0], "terrain.resolution[0]", 1, max_res));
    t.resolution.y = static_cast<std::uint32_t>(get_integer(c, (*v)[1], "terrain.resolution[1]", 1, max_res));
  }

  std::string given;
  for (const char* key : {"shapes", "png", "mesh"})
    if (find(j, key)) given += std::string(given.empty() ? "" : " and ") + "'" + key + "'";
  if (given.empty()) c.fail("terrain", "no height source; give exactly one of 'shapes', 'png' or 'mesh'");
  if (given.find(" and ") != std::string::npos)
    c.fail("terrain", given + " are mutually exclusive; give exactly one of 'shapes', 'png' or 'mesh'");

  if (const json* v = find(j, "shapes")) {
    t.source = TerrainSource::Shapes;
    if (!v->is_array() || v->empty())
      c.fail("terrain.shapes", "expected a non-empty array of shapes {\"type\": ..}, got " + got(*v));
    for (std::size_t i = 0; i < v->size(); ++i)
      t.shapes.push_back(parse_shape(c, (*v)[i], "terrain.shapes[" + std::to_string(i) + "]"));
  } else if (const json* png = find(j, "png")) {
    t.source = TerrainSource::Png;
    require_object(c, *png, "terrain.png");
    check_keys(c, *png, "terrain.png", {"path", "height_scale", "height_offset"});
    t.path = resolve_path(
        get_string(c, require(c, *png, "terrain.png", "path", "a grayscale PNG file"), "terrain.png.path"), source);
    opt_number(c, *png, "terrain.png", "height_scale", t.height_scale);
    opt_number(c, *png, "terrain.png", "height_offset", t.height_offset);
  } else if (const json* mesh = find(j, "mesh")) {
    t.source = TerrainSource::Mesh;
    require_object(c, *mesh, "terrain.mesh");
    check_keys(c, *mesh, "terrain.mesh", {"path", "scale", "offset", "render"});
    t.path = resolve_path(get_string(c, require(c, *mesh, "terrain.mesh", "path", "an OBJ file"), "terrain.mesh.path"),
                          source);
    opt_number(c, *mesh, "terrain.mesh", "scale", t.mesh_scale);
    if (const json* o = find(*mesh, "offset")) t.mesh_offset = get_vec3(c, *o, "terrain.mesh.offset");
    if (const json* r = find(*mesh, "render")) {
      if (!r->is_string() || (r->get<std::string>() != "gpu" && r->get<std::string>() != "cpu"))
        c.fail("terrain.mesh.render", "expected \"gpu\" or \"cpu\", got " + got(*r));
      t.gpu_render = r->get<std::string>() == "gpu";
    }
  }
  if (t.source != TerrainSource::Png && !find(j, "resolution"))
    c.fail("terrain.resolution", "missing required field ([nx, nz] texels, each in [1, " + std::to_string(max_res) +
                                     "]; required for 'shapes' and 'mesh')");
  return t;
}

Emitter parse_emitter(const Ctx& c, const json& j, const std::string& path) {
  require_object(c, j, path);
  check_keys(c, j, path, {"position", "direction", "speed", "radius", "rate", "start", "stop"});
  Emitter e;
  e.position = get_vec3(c, require(c, j, path, "position", "[x, y, z], m"), child(path, "position"));
  e.direction = get_vec3(c, require(c, j, path, "direction", "[x, y, z], non-zero"), child(path, "direction"));
  const auto req = [&](std::string_view key, const std::string& expected) {
    return get_number(c, require(c, j, path, key, expected), child(path, key));
  };
  e.speed = req("speed", "a number > 0, m/s");
  e.radius = req("radius", "a number >= fluid.spacing / 2, m");
  e.rate = req("rate", "a number > 0, particles/s");
  opt_number(c, j, path, "start", e.start);
  opt_number(c, j, path, "stop", e.stop);
  const double len =
      std::sqrt(e.direction.x * e.direction.x + e.direction.y * e.direction.y + e.direction.z * e.direction.z);
  if (len > 0.0 && std::isfinite(len)) e.direction /= len;  // a zero direction is validation's error
  return e;
}

RenderParams parse_render(const Ctx& c, const json& j) {
  require_object(c, j, "render");
  check_keys(c, j, "render", {"width", "height", "camera", "particles", "surface", "terrain"});
  RenderParams r;
  const std::uint64_t lo = SceneLimits::min_render_size, hi = SceneLimits::max_render_size;
  if (const json* v = find(j, "width"))
    r.width = static_cast<std::uint32_t>(get_integer(c, *v, "render.width", lo, hi));
  if (const json* v = find(j, "height"))
    r.height = static_cast<std::uint32_t>(get_integer(c, *v, "render.height", lo, hi));
  if (const json* cam = find(j, "camera")) {
    require_object(c, *cam, "render.camera");
    check_keys(c, *cam, "render.camera", {"position", "target", "fov_deg"});
    const json* pos = find(*cam, "position");
    const json* target = find(*cam, "target");
    if ((pos == nullptr) != (target == nullptr))
      c.fail(pos ? "render.camera.target" : "render.camera.position",
             "missing; give 'position' and 'target' together, or neither for the default view of the domain");
    if (pos) r.camera_position = get_vec3(c, *pos, "render.camera.position");
    if (target) r.camera_target = get_vec3(c, *target, "render.camera.target");
    opt_number(c, *cam, "render.camera", "fov_deg", r.fov_deg);
  }
  opt_bool(c, j, "render", "particles", r.particles);
  opt_bool(c, j, "render", "surface", r.surface);
  opt_bool(c, j, "render", "terrain", r.terrain);
  return r;
}

// Each "path=value" of `sets` written into the scene's JSON (load_scene's overrides): the path's
// keys split at '.', a whole number indexing an array; objects missing on the way are made; the
// value is JSON where it parses as JSON, else a string.
void apply_sets(json& root, const std::vector<std::string>& sets) {
  for (const std::string& set : sets) {
    const auto eq = set.find('=');
    if (eq == std::string::npos || eq == 0)
      throw SceneError("--set " + set + ": expected FIELD=VALUE, e.g. fluid.spacing=0.01 or blocks.0.max=[1,1,1]");
    const std::string path = set.substr(0, eq), text = set.substr(eq + 1);
    json value;
    try {
      value = json::parse(text);
    } catch (const json::exception&) {
      value = text;
    }
    json* at = &root;
    std::string walked;
    for (std::size_t start = 0; start <= path.size();) {
      const std::size_t dot = std::min(path.find('.', start), path.size());
      const std::string key = path.substr(start, dot - start);
      if (key.empty()) throw SceneError("--set " + set + ": an empty key in " + path);
      if (at->is_array()) {
        std::size_t index = 0;
        const bool whole = key.find_first_not_of("0123456789") == std::string::npos && key.size() < 10;
        if (whole) index = std::stoul(key);
        if (!whole || index >= at->size())
          throw SceneError("--set " + set + ": " + walked + " has " + std::to_string(at->size()) +
                           " entries (allowed: an index from 0 to " + std::to_string(at->size()) + " - 1)");
        at = &(*at)[index];
      } else {
        if (at->is_null()) *at = json::object();
        if (!at->is_object())
          throw SceneError("--set " + set + ": " + walked + " is " + std::string(at->type_name()) +
                           ", not an object with fields");
        at = &(*at)[key];
      }
      walked += (walked.empty() ? "" : ".") + key;
      start = dot + 1;
    }
    *at = std::move(value);
  }
}

Scene parse_in(const std::string& text, const std::string& source, const std::string& default_name,
               const std::vector<std::string>& sets = {}) {
  const Ctx c(source);
  json root;
  try {
    DuplicateKeyCheck check(c);
    root = json::parse(text, [&](int depth, json::parse_event_t ev, json& parsed) { return check(depth, ev, parsed); });
  } catch (const json::exception& e) {
    c.fail("", std::string("invalid JSON: ") + e.what());
  }
  require_object(c, root, "");
  apply_sets(root, sets);
  check_keys(c, root, "",
             {"name", "description", "domain", "gravity", "fluid", "blocks", "time", "collision", "boundary", "output",
              "terrain", "emitters", "surface", "render"});

  Scene s;
  s.name = default_name;
  if (const json* v = find(root, "name")) {
    if (!v->is_string() || v->get<std::string>().empty()) c.fail("name", "expected a non-empty string, got " + got(*v));
    s.name = v->get<std::string>();
  }
  if (const json* v = find(root, "description"))
    if (!v->is_string()) c.fail("description", "expected a string, got " + got(*v));

  s.domain = parse_box(c, require(c, root, "", "domain", "{\"min\": [x, y, z], \"max\": [x, y, z]}"), "domain");
  if (const json* v = find(root, "gravity")) s.gravity = get_vec3(c, *v, "gravity");

  const json no_fields = json::object();  // an optional object left out: its fields' defaults
  {
    const json* fv = find(root, "fluid");
    const json& f = fv ? require_object(c, *fv, "fluid") : no_fields;
    check_keys(c, f, "fluid",
               {"rest_density", "stiffness", "viscosity", "spacing", "smoothing_ratio", "clamp_negative_pressure",
                "pressure_force", "surface_tension", "artificial_viscosity", "solver", "density_error",
                "divergence_error", "min_iterations", "max_iterations", "xsph"});
    opt_number(c, f, "fluid", "rest_density", s.fluid.rest_density);
    opt_number(c, f, "fluid", "stiffness", s.fluid.stiffness);
    opt_number(c, f, "fluid", "viscosity", s.fluid.viscosity);
    opt_number(c, f, "fluid", "spacing", s.fluid.spacing);
    opt_number(c, f, "fluid", "smoothing_ratio", s.fluid.smoothing_ratio);
    opt_bool(c, f, "fluid", "clamp_negative_pressure", s.fluid.clamp_negative_pressure);
    opt_number(c, f, "fluid", "surface_tension", s.fluid.surface_tension);
    opt_number(c, f, "fluid", "artificial_viscosity", s.fluid.artificial_viscosity);
    opt_number(c, f, "fluid", "density_error", s.fluid.density_error);
    opt_number(c, f, "fluid", "divergence_error", s.fluid.divergence_error);
    opt_number(c, f, "fluid", "xsph", s.fluid.xsph);
    {
      double n = s.fluid.min_iterations;
      opt_number(c, f, "fluid", "min_iterations", n);
      if (!(n >= 0 && n <= 1000 && n == std::floor(n)))
        c.fail("fluid.min_iterations",
               "value " + got(f["min_iterations"]) + " is out of range; allowed: a whole number in [0, 1000]");
      s.fluid.min_iterations = static_cast<std::uint32_t>(n);
      n = s.fluid.max_iterations;
      opt_number(c, f, "fluid", "max_iterations", n);
      if (!(n >= 1 && n <= 1000 && n == std::floor(n)))
        c.fail("fluid.max_iterations",
               "value " + got(f["max_iterations"]) + " is out of range; allowed: a whole number in [1, 1000]");
      s.fluid.max_iterations = static_cast<std::uint32_t>(n);
    }
    if (const json* v = find(f, "solver")) {
      const std::string name = v->is_string() ? v->get<std::string>() : "";
      if (name == solver_name(Solver::Wcsph)) s.fluid.solver = Solver::Wcsph;
      else if (name == solver_name(Solver::Dfsph)) s.fluid.solver = Solver::Dfsph;
      else c.fail("fluid.solver", "expected \"wcsph\" or \"dfsph\", got " + got(*v));
    }
    if (find(f, "xsph") && s.fluid.solver != Solver::Dfsph)
      c.fail("fluid.xsph",
             "is the DFSPH solver's velocity smoothing; with fluid.solver \"wcsph\" allowed: no "
             "xsph (WCSPH damps with fluid.artificial_viscosity)");
    if (const json* v = find(f, "pressure_force")) {
      const std::string name = v->is_string() ? v->get<std::string>() : "";
      if (name == pressure_force_name(PressureForce::Conservative))
        s.fluid.pressure_force = PressureForce::Conservative;
      else if (name == pressure_force_name(PressureForce::Paper)) s.fluid.pressure_force = PressureForce::Paper;
      else c.fail("fluid.pressure_force", "expected \"conservative\" or \"paper\", got " + got(*v));
    }
  }

  if (const json* bp = find(root, "blocks")) {  // optional when emitters supply the liquid
    const json& b = *bp;
    if (!b.is_array()) c.fail("blocks", "expected an array of boxes, got " + got(b));
    for (std::size_t i = 0; i < b.size(); ++i)
      s.blocks.push_back(parse_box(c, b[i], "blocks[" + std::to_string(i) + "]"));
  } else if (!find(root, "emitters")) {
    c.fail("blocks", "missing: the scene has no particles; give 'blocks' (boxes filled with liquid) or 'emitters'");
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
    if (find(*v, "wall_pressure"))
      c.fail("collision.wall_pressure",
             "replaced by 'boundary.particles' (the walls and the terrain as boundary particles, scene_format.md)");
    check_keys(c, *v, "collision", {"coefficient"});
    opt_number(c, *v, "collision", "coefficient", s.collision_coefficient);
  }

  if (const json* v = find(root, "boundary")) {
    require_object(c, *v, "boundary");
    check_keys(c, *v, "boundary", {"particles", "viscosity", "adhesion"});
    opt_bool(c, *v, "boundary", "particles", s.boundary.particles);
    opt_number(c, *v, "boundary", "viscosity", s.boundary.viscosity);
    opt_number(c, *v, "boundary", "adhesion", s.boundary.adhesion);
  }

  if (const json* v = find(root, "output")) {
    require_object(c, *v, "output");
    check_keys(c, *v, "output", {"every", "particles", "surface"});
    opt_number(c, *v, "output", "every", s.output.every);
    opt_bool(c, *v, "output", "particles", s.output.particles);
    opt_bool(c, *v, "output", "surface", s.output.surface);
  }

  if (const json* v = find(root, "surface")) {
    require_object(c, *v, "surface");
    check_keys(c, *v, "surface", {"cell_ratio", "anisotropic", "max_stretch", "centre_smoothing", "mesh_smoothing"});
    opt_number(c, *v, "surface", "cell_ratio", s.surface.cell_ratio);
    opt_bool(c, *v, "surface", "anisotropic", s.surface.anisotropic);
    opt_number(c, *v, "surface", "max_stretch", s.surface.max_stretch);
    opt_number(c, *v, "surface", "centre_smoothing", s.surface.centre_smoothing);
    double n = s.surface.mesh_smoothing;
    opt_number(c, *v, "surface", "mesh_smoothing", n);
    if (!(n >= 0 && n <= 50 && n == std::floor(n)))
      c.fail("surface.mesh_smoothing",
             "value " + got((*v)["mesh_smoothing"]) + " is out of range; allowed: a whole number in [0, 50] (0: none)");
    s.surface.mesh_smoothing = static_cast<std::uint32_t>(n);
  }

  if (const json* v = find(root, "render")) s.render = parse_render(c, *v);
  if (const json* v = find(root, "terrain")) s.terrain = parse_terrain(c, *v, s.domain, source);
  if (const json* v = find(root, "emitters")) {
    if (!v->is_array()) c.fail("emitters", "expected an array of emitters, got " + got(*v));
    for (std::size_t i = 0; i < v->size(); ++i)
      s.emitters.push_back(parse_emitter(c, (*v)[i], "emitters[" + std::to_string(i) + "]"));
  }

  scene_check::validate(s, c);
  return s;
}

}  // namespace

const char* solver_name(Solver s) { return s == Solver::Dfsph ? "dfsph" : "wcsph"; }
const char* pressure_force_name(PressureForce f) { return f == PressureForce::Paper ? "paper" : "conservative"; }

Scene parse_scene(const std::string& json_text, const std::string& source) {
  return parse_in(json_text, source, source);
}

Scene load_scene(const std::string& path) { return load_scene(path, {}); }

Scene load_scene(const std::string& path, const std::vector<std::string>& sets) {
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
  return parse_in(text, path, fs::path(path).stem().string(), sets);
}

}  // namespace fluid
