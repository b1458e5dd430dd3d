// terrain.cpp - height fields: bilinear lookups, normals, procedural shapes, PNG and OBJ sources.
#include "fluid/terrain.h"

#include <glm/geometric.hpp>
#if FLUID_WITH_PNG
#include <png.h>
#endif
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <numbers>

namespace fluid {
namespace {

constexpr std::uint32_t kMaxTexels = SceneLimits::max_terrain_resolution;

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// One axis of the bilinear lookup; see sample_height for the formula.
struct Axis {
  std::uint32_t i0, i1;
  double f;
};

Axis axis(double x, double min, double texel, std::uint32_t n) {
  if (n <= 1) return {0, 0, 0.0};
  double u = (x - min) / texel - 0.5;
  u = u > 0.0 ? std::min(u, static_cast<double>(n - 1)) : 0.0;  // clamp; NaN goes to 0
  const auto i0 = std::min(static_cast<std::uint32_t>(std::floor(u)), n - 2);
  return {i0, i0 + 1, u - static_cast<double>(i0)};
}

template <class T, class F>
auto bilinear(const HeightField& f, double x, double z, F&& at) {
  const glm::dvec2 t = f.texel();
  const Axis ax = axis(x, f.min.x, t.x, f.nx), az = axis(z, f.min.y, t.y, f.nz);
  const T a = at(ax.i0 + f.nx * az.i0), b = at(ax.i1 + f.nx * az.i0);
  const T c = at(ax.i0 + f.nx * az.i1), d = at(ax.i1 + f.nx * az.i1);
  const T lo = a + (b - a) * ax.f, hi = c + (d - c) * ax.f;
  return lo + (hi - lo) * az.f;
}

// --- procedural shapes ---

std::uint32_t fmix32(std::uint32_t h) {
  h ^= h >> 16;
  h *= 0x85EBCA6Bu;
  h ^= h >> 13;
  h *= 0xC2B2AE35u;
  h ^= h >> 16;
  return h;
}

// A value in [0, 1] per lattice point; integer arithmetic only, so identical on every platform.
double lattice_value(std::int64_t i, std::int64_t k, std::uint32_t seed) {
  const std::uint32_t h =
      fmix32(static_cast<std::uint32_t>(i) ^ fmix32(static_cast<std::uint32_t>(k) ^ fmix32(seed + 0x9E3779B9u)));
  return static_cast<double>(h) / 4294967295.0;
}

double shape_height(const TerrainShape& s, glm::dvec2 p) {
  switch (s.type) {
    case ShapeType::Plane: return s.height;
    case ShapeType::Slope:
      return std::tan(s.angle_deg * std::numbers::pi / 180.0) * glm::dot(p - s.point, glm::normalize(s.direction));
    case ShapeType::Step: return glm::dot(p - s.point, glm::normalize(s.direction)) >= 0.0 ? s.height : 0.0;
    case ShapeType::Pit: return glm::length(p - s.point) < s.radius ? -s.depth : 0.0;
    case ShapeType::Ridges:
      // |sin| has sharp valleys and round crests.
      return s.amplitude *
             std::abs(std::sin(std::numbers::pi * glm::dot(p, glm::normalize(s.direction)) / s.wavelength));
    case ShapeType::Spikes: {
      // The nearest lattice point's cone is the highest one, overlapping or not.
      const glm::dvec2 q = s.point + s.spacing * glm::round((p - s.point) / s.spacing);
      return s.height * std::max(0.0, 1.0 - glm::length(p - q) / s.radius);
    }
    case ShapeType::Noise: {
      const glm::dvec2 g = p / s.wavelength;
      const double gi = std::floor(g.x), gk = std::floor(g.y);
      const double fx = g.x - gi, fz = g.y - gk;
      const auto i = static_cast<std::int64_t>(gi), k = static_cast<std::int64_t>(gk);
      const double v00 = lattice_value(i, k, s.seed), v10 = lattice_value(i + 1, k, s.seed);
      const double v01 = lattice_value(i, k + 1, s.seed), v11 = lattice_value(i + 1, k + 1, s.seed);
      const double lo = v00 + (v10 - v00) * fx, hi = v01 + (v11 - v01) * fx;
      return s.amplitude * (lo + (hi - lo) * fz);
    }
  }
  return 0.0;
}

// --- PNG ---

#if FLUID_WITH_PNG

enum class PngStatus { Ok, Error, Colour, TooLarge };

struct PngInfo {
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, color_type = 0;
  char error[256] = {};
};

void png_fail(png_structp png, png_const_charp msg) {
  auto* info = static_cast<PngInfo*>(png_get_error_ptr(png));
  std::snprintf(info->error, sizeof info->error, "%s", msg);
  png_longjmp(png, 1);
}

void png_warn(png_structp, png_const_charp) {}

// libpng reports errors by longjmp: this function keeps only trivially destructible locals, and
// the pixel buffer lives in the caller's frame, so nothing is skipped or left indeterminate.
PngStatus read_png(std::FILE* fp, PngInfo& info, std::vector<unsigned char>& pixels) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &info, png_fail, png_warn);
  if (!png) {
    std::snprintf(info.error, sizeof info.error, "out of memory");
    return PngStatus::Error;
  }
  png_infop pi = png_create_info_struct(png);
  if (!pi) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    std::snprintf(info.error, sizeof info.error, "out of memory");
    return PngStatus::Error;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &pi, nullptr);
    return PngStatus::Error;
  }
  png_init_io(png, fp);
  png_read_info(png, pi);
  info.width = png_get_image_width(png, pi);
  info.height = png_get_image_height(png, pi);
  info.bit_depth = png_get_bit_depth(png, pi);
  info.color_type = png_get_color_type(png, pi);
  PngStatus status = PngStatus::Ok;
  if (info.color_type & PNG_COLOR_MASK_COLOR) {  // RGB, RGBA and palette images
    status = PngStatus::Colour;
  } else if (info.width > kMaxTexels || info.height > kMaxTexels) {
    status = PngStatus::TooLarge;
  } else {
    if (info.bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);  // 1/2/4-bit: scaled to 0..255
    if (info.color_type & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
    const int passes = png_set_interlace_handling(png);  // Adam7: each pass rewrites the rows
    png_read_update_info(png, pi);
    const std::size_t row = png_get_rowbytes(png, pi);
    pixels.resize(row * info.height);
    for (int pass = 0; pass < passes; ++pass)
      for (png_uint_32 r = 0; r < info.height; ++r) png_read_row(png, pixels.data() + row * r, nullptr);
    png_read_end(png, nullptr);
  }
  png_destroy_read_struct(&png, &pi, nullptr);
  return status;
}

void load_png(const TerrainSpec& t, HeightField& f) {
  const std::string& path = t.path;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw SceneError(path + ": cannot read terrain PNG: is a directory");
  std::FILE* fp = std::fopen(path.c_str(), "rb");
  if (!fp) throw SceneError(path + ": cannot open terrain PNG: " + std::strerror(errno));
  unsigned char sig[8] = {};
  const std::size_t got = std::fread(sig, 1, sizeof sig, fp);
  if (got != sizeof sig || png_sig_cmp(sig, 0, sizeof sig) != 0) {
    std::fclose(fp);
    throw SceneError(path + ": terrain PNG: not a PNG file (bad signature)");
  }
  std::rewind(fp);
  PngInfo info;
  std::vector<unsigned char> pixels;
  const PngStatus status = read_png(fp, info, pixels);
  std::fclose(fp);
  switch (status) {
    case PngStatus::Ok: break;
    case PngStatus::Error: throw SceneError(path + ": cannot read terrain PNG: " + info.error);
    case PngStatus::Colour:
      throw SceneError(path + ": terrain PNG is a colour image (PNG colour type " + std::to_string(info.color_type) +
                       "); a height map must be grayscale (8- or 16-bit, optionally with alpha)");
    case PngStatus::TooLarge:
      throw SceneError(path + ": terrain PNG is " + std::to_string(info.width) + " x " + std::to_string(info.height) +
                       " pixels; at most " + std::to_string(kMaxTexels) + " x " + std::to_string(kMaxTexels) +
                       " are allowed");
  }
  if (info.width == 0 || info.height == 0) throw SceneError(path + ": terrain PNG has no pixels (0 x 0)");
  if (t.resolution != glm::uvec2(0u) && t.resolution != glm::uvec2(info.width, info.height))
    throw SceneError(path + ": terrain.resolution [" + std::to_string(t.resolution.x) + ", " +
                     std::to_string(t.resolution.y) + "] does not match the PNG's size " + std::to_string(info.width) +
                     " x " + std::to_string(info.height) + " (leave it out to use the image's)");
  const bool wide = info.bit_depth == 16;
  const double max_value = wide ? 65535.0 : 255.0;
  f.nx = info.width;
  f.nz = info.height;
  f.height.resize(std::size_t{f.nx} * f.nz);
  for (std::uint32_t k = 0; k < f.nz; ++k)
    for (std::uint32_t i = 0; i < f.nx; ++i) {
      const std::size_t at = (std::size_t{k} * f.nx + i) * (wide ? 2 : 1);
      const unsigned v = wide ? (unsigned{pixels[at]} << 8 | pixels[at + 1]) : pixels[at];  // PNG is big-endian
      f.height[i + std::size_t{f.nx} * k] = static_cast<float>(t.height_offset + t.height_scale * v / max_value);
    }
}

#else
void load_png(const TerrainSpec& t, HeightField&) {
  throw SceneError(t.path +
                   ": cannot read terrain PNG: built without PNG support (configured with "
                   "FLUID_WITH_PNG=OFF, no libpng); use a shapes or mesh terrain");
}
#endif  // FLUID_WITH_PNG

void check_extents(const Scene& scene, const TerrainSpec& t) {
  const Box& d = scene.domain;
  const auto shown = [](glm::dvec2 v) { return "[" + num(v.x) + ", " + num(v.y) + "]"; };
  if (!(t.max.x > t.min.x && t.max.y > t.min.y))
    throw SceneError(scene.name + ": terrain: max " + shown(t.max) + " must exceed min " + shown(t.min) +
                     " on x and z");
  if (t.min.x < d.min.x || t.max.x > d.max.x || t.min.y < d.min.z || t.max.y > d.max.z)
    throw SceneError(scene.name + ": terrain: extents " + shown(t.min) + " - " + shown(t.max) +
                     " are not inside the domain's x and z extents [" + num(d.min.x) + ", " + num(d.min.z) + "] - [" +
                     num(d.max.x) + ", " + num(d.max.z) + "]");
}

void check_resolution(const Scene& scene, glm::uvec2 r) {
  if (r.x == 0 || r.y == 0)
    throw SceneError(scene.name + ": terrain.resolution: [" + std::to_string(r.x) + ", " + std::to_string(r.y) +
                     "] is a zero-size map; allowed: [1, " + std::to_string(kMaxTexels) + "] texels per axis");
  if (r.x > kMaxTexels || r.y > kMaxTexels)
    throw SceneError(scene.name + ": terrain.resolution: [" + std::to_string(r.x) + ", " + std::to_string(r.y) +
                     "] texels; at most " + std::to_string(kMaxTexels) + " x " + std::to_string(kMaxTexels) +
                     " are allowed");
}

}  // namespace

// Bilinear lookup, mirrored exactly by shaders_hlsl/terrain.hlsli. Per axis (x shown; z is the
// same with min.y, texel.y, nz):
//   u  = (x - min.x) / texel.x - 0.5        texel centres sit at integer u
//   u  = clamp(u, 0, nx - 1)                clamp to edge
//   i0 = min(floor(u), nx - 2), i1 = i0 + 1, fu = u - i0     (nx == 1: i0 = i1 = 0, fu = 0)
// then H = lerp(lerp(H[i0,k0], H[i1,k0], fu), lerp(H[i0,k1], H[i1,k1], fu), fz), lerp(a, b, t) =
// a + (b - a) t, with H[i,k] = height[i + nx k].
double sample_height(const HeightField& f, double x, double z) {
  if (f.empty()) return -HUGE_VAL;  // no terrain: nothing is below it
  return bilinear<double>(f, x, z, [&](std::size_t i) { return static_cast<double>(f.height[i]); });
}

glm::dvec3 sample_normal(const HeightField& f, double x, double z) {
  if (f.empty() || f.normal.size() != f.height.size()) return {0.0, 1.0, 0.0};
  const glm::dvec3 n = bilinear<glm::dvec3>(f, x, z, [&](std::size_t i) { return glm::dvec3(f.normal[i]); });
  const double len = glm::length(n);
  return len > 0.0 ? n / len : glm::dvec3(0.0, 1.0, 0.0);
}

void compute_normals(HeightField& f) {
  f.normal.assign(f.height.size(), glm::vec3(0.0f, 1.0f, 0.0f));
  if (f.empty()) return;
  const glm::dvec2 t = f.texel();
  const auto h = [&](std::uint32_t i, std::uint32_t k) {
    return static_cast<double>(f.height[i + std::size_t{f.nx} * k]);
  };
  // Central difference inside, one-sided at the border, zero along an axis of one texel.
  const auto diff = [](auto at, std::uint32_t i, std::uint32_t n, double step) {
    if (n < 2) return 0.0;
    const std::uint32_t lo = i == 0 ? 0 : i - 1, hi = i + 1 == n ? i : i + 1;
    return (at(hi) - at(lo)) / (step * (hi - lo));
  };
  for (std::uint32_t k = 0; k < f.nz; ++k)
    for (std::uint32_t i = 0; i < f.nx; ++i) {
      const double dx = diff([&](std::uint32_t a) { return h(a, k); }, i, f.nx, t.x);
      const double dz = diff([&](std::uint32_t a) { return h(i, a); }, k, f.nz, t.y);
      f.normal[i + std::size_t{f.nx} * k] = glm::vec3(glm::normalize(glm::dvec3(-dx, 1.0, -dz)));
    }
}

TriangleMesh load_obj(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw SceneError(path + ": cannot read OBJ mesh: is a directory");
  if (std::FILE* fp = std::fopen(path.c_str(), "rb")) {
    std::fclose(fp);
  } else {
    throw SceneError(path + ": cannot open OBJ mesh: " + std::strerror(errno));
  }
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(path, config)) {
    std::string why = reader.Error();
    while (!why.empty() && (why.back() == '\n' || why.back() == '\r')) why.pop_back();
    throw SceneError(path + ": cannot parse OBJ mesh: " + (why.empty() ? std::string("unknown error") : why));
  }
  TriangleMesh mesh;
  const auto& v = reader.GetAttrib().vertices;
  mesh.vertices.reserve(v.size() / 3);
  for (std::size_t i = 0; i + 2 < v.size(); i += 3) mesh.vertices.emplace_back(v[i], v[i + 1], v[i + 2]);
  const auto nv = static_cast<long long>(mesh.vertices.size());
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    const auto& idx = shape.mesh.indices;
    std::size_t at = 0;
    for (const unsigned char fv : shape.mesh.num_face_vertices) {
      if (fv != 3 || at + 3 > idx.size())
        throw SceneError(path + ": OBJ mesh: face with " + std::to_string(fv) + " vertices in '" + shape.name +
                         "' after triangulation");
      glm::uvec3 tri;
      for (int c = 0; c < 3; ++c) {
        const long long vi = idx[at + static_cast<std::size_t>(c)].vertex_index;
        if (vi < 0 || vi >= nv)
          throw SceneError(path + ": OBJ mesh: face refers to vertex " + std::to_string(vi + 1) + " of " +
                           std::to_string(nv));
        tri[c] = static_cast<std::uint32_t>(vi);
      }
      mesh.triangles.push_back(tri);
      at += 3;
    }
  }
  if (mesh.triangles.empty())
    throw SceneError(path + ": OBJ mesh has no faces (" + std::to_string(mesh.vertices.size()) + " vertices)");
  return mesh;
}

HeightField rasterise_mesh(const TriangleMesh& mesh, glm::dvec2 min, glm::dvec2 max, glm::uvec2 resolution,
                           double floor) {
  HeightField f;
  f.min = min;
  f.max = max;
  f.nx = resolution.x;
  f.nz = resolution.y;
  // Rounding to float is monotonic, so the float maximum is the rounded double maximum.
  f.height.assign(std::size_t{f.nx} * f.nz, -HUGE_VALF);
  if (f.empty()) return f;
  const glm::dvec2 t = f.texel();
  // Barycentric tolerance: a centre on an edge shared by two triangles is inside both, so
  // shared edges leave no holes; beyond an edge the extrapolation is off by at most eps times the triangle's rise.
  constexpr double eps = 1e-9;
  // Index range of the texel centres in [lo, hi] along one axis, a centre wider on each side
  // (the barycentric test decides).
  const auto range = [](double lo, double hi, double m, double step, std::uint32_t n, std::uint32_t& a,
                        std::uint32_t& b) {
    const double ua = std::floor((lo - m) / step - 0.5), ub = std::ceil((hi - m) / step - 0.5);
    if (!(ub >= 0.0) || !(ua <= n - 1.0)) return false;  // also rejects NaN
    a = static_cast<std::uint32_t>(std::max(ua, 0.0));
    b = static_cast<std::uint32_t>(std::min(ub, n - 1.0));
    return true;
  };
  for (const glm::uvec3& tri : mesh.triangles) {
    if (tri.x >= mesh.vertices.size() || tri.y >= mesh.vertices.size() || tri.z >= mesh.vertices.size()) continue;
    const glm::dvec3 &a = mesh.vertices[tri.x], &b = mesh.vertices[tri.y], &c = mesh.vertices[tri.z];
    const glm::dvec2 pa(a.x, a.z), pb(b.x, b.z), pc(c.x, c.z);
    const auto cross = [](glm::dvec2 u, glm::dvec2 v) { return u.x * v.y - u.y * v.x; };
    const double area = cross(pb - pa, pc - pa);
    // Edge-on from above (a vertical face): its top edge belongs to the faces beside it.
    if (!(std::abs(area) > 0.0)) continue;
    std::uint32_t i0, i1, k0, k1;
    if (!range(std::min({pa.x, pb.x, pc.x}), std::max({pa.x, pb.x, pc.x}), min.x, t.x, f.nx, i0, i1)) continue;
    if (!range(std::min({pa.y, pb.y, pc.y}), std::max({pa.y, pb.y, pc.y}), min.y, t.y, f.nz, k0, k1)) continue;
    for (std::uint32_t k = k0; k <= k1; ++k)
      for (std::uint32_t i = i0; i <= i1; ++i) {
        const glm::dvec2 p = min + t * (glm::dvec2(i, k) + 0.5);
        const double wa = cross(pb - p, pc - p) / area, wb = cross(pc - p, pa - p) / area;
        const double wc = 1.0 - wa - wb;
        if (wa < -eps || wb < -eps || wc < -eps) continue;
        const double y = wa * a.y + wb * b.y + wc * c.y;
        float& h = f.height[i + std::size_t{f.nx} * k];
        h = std::max(h, static_cast<float>(y));
      }
  }
  for (float& h : f.height)
    if (h == -HUGE_VALF) h = static_cast<float>(floor);
  return f;
}

HeightField build_height_field(const Scene& scene) {
  const TerrainSpec t =
      scene.terrain.extents({scene.domain.min.x, scene.domain.min.z}, {scene.domain.max.x, scene.domain.max.z});
  HeightField f;
  if (!t.present()) return f;
  check_extents(scene, t);
  f.min = t.min;
  f.max = t.max;
  switch (t.source) {
    case TerrainSource::None: return f;
    case TerrainSource::Shapes: {
      check_resolution(scene, t.resolution);
      f.nx = t.resolution.x;
      f.nz = t.resolution.y;
      f.height.resize(std::size_t{f.nx} * f.nz);
      const glm::dvec2 texel = f.texel();
      for (std::uint32_t k = 0; k < f.nz; ++k)
        for (std::uint32_t i = 0; i < f.nx; ++i) {
          const glm::dvec2 p = f.min + texel * (glm::dvec2(i, k) + 0.5);
          double y = 0.0;
          for (const TerrainShape& s : t.shapes) y += shape_height(s, p);
          f.height[i + std::size_t{f.nx} * k] = static_cast<float>(y);
        }
      break;
    }
    case TerrainSource::Png:
      if (t.resolution != glm::uvec2(0u)) check_resolution(scene, t.resolution);
      load_png(t, f);
      break;
    case TerrainSource::Mesh: {
      check_resolution(scene, t.resolution);
      TriangleMesh mesh = load_obj(t.path);
      for (glm::dvec3& v : mesh.vertices) v = v * t.mesh_scale + t.mesh_offset;
      f = rasterise_mesh(mesh, t.min, t.max, t.resolution, scene.domain.min.y);
      break;
    }
  }
  compute_normals(f);
  return f;
}

void check_above_terrain(const Scene& scene, const HeightField& f) {
  if (f.empty()) return;
  const double sp = scene.fluid.spacing;
  for (std::size_t b = 0; b < scene.blocks.size(); ++b) {
    // The block's columns of seeded particles (seed_particles: min + spacing (i + 1/2)) and its
    // lowest layer, against the ground under each.
    const Box& box = scene.blocks[b];
    const auto n = [&](int a) { return static_cast<std::int64_t>(std::floor((box.max[a] - box.min[a]) / sp + 1e-9)); };
    const double lowest = box.min.y + 0.5 * sp;
    double worst = 0.0, wx = 0.0, wz = 0.0, ground = 0.0;
    for (std::int64_t k = 0; k < n(2); ++k)
      for (std::int64_t i = 0; i < n(0); ++i) {
        const double x = box.min.x + sp * (static_cast<double>(i) + 0.5);
        const double z = box.min.z + sp * (static_cast<double>(k) + 0.5);
        const double g = sample_height(f, x, z);
        if (g - lowest > worst) worst = g - lowest, wx = x, wz = z, ground = g;
      }
    if (worst > 0.0) {
      const std::string path = "blocks[" + std::to_string(b) + "]";
      throw SceneError(scene.name + ": " + path + " lies partly inside the terrain: at (x, z) = (" + num(wx) + ", " +
                       num(wz) + ") the ground is at y = " + num(ground) + " m and the block's lowest particles at " +
                       num(lowest) + " m; raise " + path + ".min.y to at least " + num(box.min.y + worst) +
                       " m, or move the block off the ground's rise");
    }
  }
  for (std::size_t e = 0; e < scene.emitters.size(); ++e) {
    const glm::dvec3 x = scene.emitters[e].position;
    const double g = sample_height(f, x.x, x.z);
    if (x.y < g) {
      const std::string path = "emitters[" + std::to_string(e) + "]";
      throw SceneError(scene.name + ": " + path + ".position (" + num(x.x) + ", " + num(x.y) + ", " + num(x.z) +
                       ") is inside the terrain, whose ground there is at y = " + num(g) +
                       " m; raise it above the ground");
    }
  }
}

}  // namespace fluid
