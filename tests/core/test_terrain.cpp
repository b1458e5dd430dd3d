// test_terrain.cpp - height fields: lookups, normals, shapes, PNG and OBJ sources; every terrain
// source parsed from a scene; the plan's terrain textures. (The terrain's and the emitters' bad
// fields: test_terrain_fields.cpp.)
#include "fluid/plan.h"
#include "fluid/scene.h"
#include "fluid/terrain.h"

#include "pass_check.h"
#include "scene_json.h"
#include "temp_dir.h"

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>
#include <png.h>

#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

using fluid::HeightField;
using fluid::Scene;
using fluid::SceneError;
using fluid::ShapeType;
using fluid::TerrainShape;
using fluid::TerrainSource;
using Catch::Contains;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

using fluid::test::base_scene;
using fluid::test::parse;
using fluid::test::TempDir;

void write_text(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// Rows of `bytes` are written top to bottom; 16-bit samples big-endian, as PNG stores them.
bool write_png(const std::string& path, png_uint_32 w, png_uint_32 h, int depth, int color_type,
               const std::vector<unsigned char>& bytes, bool interlaced = false) {
  std::FILE* fp = std::fopen(path.c_str(), "wb");
  if (!fp) return false;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(fp);
    return false;
  }
  png_init_io(png, fp);
  png_set_IHDR(png, info, w, h, depth, color_type, interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  const int passes = png_set_interlace_handling(png);
  const std::size_t row = png_get_rowbytes(png, info);
  for (int pass = 0; pass < passes; ++pass)
    for (png_uint_32 r = 0; r < h; ++r) png_write_row(png, bytes.data() + row * r);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(fp);
  return true;
}

// A valid code-built scene over the unit square with a terrain of `source`; tests fill it in.
Scene terrain_scene(TerrainSource source = TerrainSource::Shapes) {
  Scene s;
  s.name = "terrain";
  s.domain = {{0.0, -0.5, 0.0}, {1.0, 1.0, 1.0}};
  s.fluid.spacing = 0.05;
  s.blocks = {{{0.0, 0.5, 0.0}, {0.2, 0.7, 0.2}}};
  s.time.duration = 1.0;
  s.terrain.source = source;
  s.terrain.min = {0.0, 0.0};
  s.terrain.max = {1.0, 1.0};
  s.terrain.resolution = {10, 10};
  return s;
}

HeightField with_shape(const TerrainShape& shape) {
  Scene s = terrain_scene();
  s.terrain.shapes = {shape};
  fluid::validate_scene(s);
  return fluid::build_height_field(s);
}

// Height at texel (i, k) of a 10 x 10 map of the unit square: centre (0.05 + 0.1 i, 0.05 + 0.1 k).
double at(const HeightField& f, std::uint32_t i, std::uint32_t k) { return f.height[i + f.nx * k]; }

const char* const kQuadObj = "v 0 0 0\nv 1 0 0\nv 1 1 1\nv 0 1 1\nf 1 2 3 4\n";
const char* const kTetraObj = "# tetrahedron\nv 0 0 0\nv 1 0 0\nv 0 0 1\nv 0 1 0\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";

// A square pyramid over [0.1, 0.9]^2 with its apex at height 0.4 over the centre, and its base.
fluid::TriangleMesh pyramid() {
  fluid::TriangleMesh m;
  m.vertices = {{0.1, 0.0, 0.1}, {0.9, 0.0, 0.1}, {0.9, 0.0, 0.9}, {0.1, 0.0, 0.9}, {0.5, 0.4, 0.5}};
  m.triangles = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}, {0, 2, 1}, {0, 3, 2}};
  return m;
}

double pyramid_height(double x, double z) {
  const double d = std::max(std::abs(x - 0.5), std::abs(z - 0.5));
  return d <= 0.4 ? 0.4 - d : -HUGE_VAL;
}

}  // namespace

TEST_CASE("sample_height is bilinear between texel centres and clamps outside", "[terrain]") {
  HeightField f;
  f.min = {0.0, 0.0};
  f.max = {3.0, 3.0};  // texel 1: centres at 0.5, 1.5, 2.5
  f.nx = f.nz = 3;
  f.height = {1, 2,  4,  //
              8, 16, 32, 64, 128, 256};
  for (std::uint32_t k = 0; k < 3; ++k)
    for (std::uint32_t i = 0; i < 3; ++i) CHECK(fluid::sample_height(f, i + 0.5, k + 0.5) == f.height[i + 3 * k]);
  CHECK(fluid::sample_height(f, 1.0, 0.5) == 1.5);                     // between two centres
  CHECK(fluid::sample_height(f, 1.0, 1.0) == (1 + 2 + 8 + 16) / 4.0);  // between four
  CHECK(fluid::sample_height(f, 2.25, 2.0) == Approx(0.5 * (16 + 0.75 * 16) + 0.5 * (128 + 0.75 * 128)));
  CHECK(fluid::sample_height(f, -5.0, 0.5) == 1);  // clamped to the edge
  CHECK(fluid::sample_height(f, 0.2, 0.0) == 1);   // inside the map but outside the centres
  CHECK(fluid::sample_height(f, 10.0, 10.0) == 256);
  CHECK(fluid::sample_height(f, -1.0, 1.0) == (1 + 8) / 2.0);
  CHECK(fluid::sample_height(f, 3.0, 1.0) == (4 + 32) / 2.0);

  HeightField one;  // one texel along x: constant along x
  one.min = {0.0, 0.0};
  one.max = {1.0, 2.0};
  one.nx = 1;
  one.nz = 2;
  one.height = {3, 5};
  CHECK(fluid::sample_height(one, 0.9, 0.5) == 3);
  CHECK(fluid::sample_height(one, -4.0, 1.0) == 4);

  CHECK(std::isinf(fluid::sample_height(HeightField{}, 0.0, 0.0)));
}

TEST_CASE("sample_normal blends and normalises", "[terrain]") {
  HeightField f;
  f.min = {0.0, 0.0};
  f.max = {2.0, 1.0};
  f.nx = 2;
  f.nz = 1;
  f.height = {0, 0};
  f.normal = {{0, 1, 0}, {1, 0, 0}};
  CHECK(fluid::sample_normal(f, 0.5, 0.5) == glm::dvec3(0, 1, 0));
  const glm::dvec3 mid = fluid::sample_normal(f, 1.0, 0.5);
  CHECK(mid.x == Approx(std::sqrt(0.5)));
  CHECK(mid.y == Approx(std::sqrt(0.5)));
  CHECK(glm::length(mid) == Approx(1.0));
}

TEST_CASE("normals of a slope are the analytic normal, borders included", "[terrain]") {
  TerrainShape slope;
  slope.type = ShapeType::Slope;
  slope.angle_deg = 30.0;
  slope.point = {0.5, 0.5};
  slope.direction = {1.0, 2.0};
  const HeightField f = with_shape(slope);
  const glm::dvec2 d = glm::normalize(slope.direction);
  const double g = std::tan(std::numbers::pi / 6.0);
  const glm::dvec3 n = glm::normalize(glm::dvec3(-g * d.x, 1.0, -g * d.y));
  REQUIRE(f.normal.size() == 100);
  for (const glm::vec3& m : f.normal) {
    CHECK(m.x == Approx(n.x).margin(1e-5));
    CHECK(m.y == Approx(n.y).margin(1e-5));
    CHECK(m.z == Approx(n.z).margin(1e-5));
  }
  const glm::dvec3 s = fluid::sample_normal(f, 0.33, 0.71);
  CHECK(glm::length(s - n) < 1e-5);
  CHECK(fluid::sample_height(f, 0.8, 0.9) == Approx(g * glm::dot(glm::dvec2(0.3, 0.4), d)).margin(1e-6));
}

TEST_CASE("compute_normals uses one-sided differences at the border", "[terrain]") {
  HeightField f;
  f.min = {0.0, 0.0};
  f.max = {3.0, 1.0};
  f.nx = 3;
  f.nz = 1;
  f.height = {0, 1, 3};
  fluid::compute_normals(f);
  const auto expect = [](double slope) { return glm::vec3(glm::normalize(glm::dvec3(-slope, 1, 0))); };
  CHECK(glm::length(f.normal[0] - expect(1.0)) < 1e-6f);
  CHECK(glm::length(f.normal[1] - expect(1.5)) < 1e-6f);
  CHECK(glm::length(f.normal[2] - expect(2.0)) < 1e-6f);
}

TEST_CASE("each shape's height at chosen points", "[terrain]") {
  TerrainShape s;
  SECTION("plane") {
    s.type = ShapeType::Plane;
    s.height = 0.3;
    const HeightField f = with_shape(s);
    for (float h : f.height) CHECK(h == Approx(0.3));
  }
  SECTION("slope") {
    s.type = ShapeType::Slope;
    s.angle_deg = 45.0;
    s.point = {0.5, 0.5};
    s.direction = {2.0, 0.0};  // normalised
    const HeightField f = with_shape(s);
    CHECK(at(f, 9, 3) == Approx(0.45));
    CHECK(at(f, 0, 7) == Approx(-0.45));
  }
  SECTION("step: a vertical cliff between two texels") {
    s.type = ShapeType::Step;
    s.height = 0.2;
    s.point = {0.5, 0.0};
    s.direction = {1.0, 0.0};
    const HeightField f = with_shape(s);
    CHECK(at(f, 4, 2) == 0.0f);
    CHECK(at(f, 5, 2) == Approx(0.2));
    CHECK(at(f, 0, 9) == 0.0f);
    CHECK(at(f, 9, 0) == Approx(0.2));
  }
  SECTION("pit") {
    s.type = ShapeType::Pit;
    s.point = {0.5, 0.5};
    s.radius = 0.2;
    s.depth = 0.1;
    const HeightField f = with_shape(s);
    CHECK(at(f, 4, 4) == Approx(-0.1));
    CHECK(at(f, 5, 3) == Approx(-0.1));  // d = 0.158
    CHECK(at(f, 6, 6) == 0.0f);          // d = 0.212
    CHECK(at(f, 0, 0) == 0.0f);
  }
  SECTION("ridges") {
    s.type = ShapeType::Ridges;
    s.direction = {1.0, 0.0};
    s.wavelength = 0.4;
    s.amplitude = 0.1;
    const HeightField f = with_shape(s);
    for (std::uint32_t i = 0; i < 10; ++i)
      CHECK(at(f, i, 5) == Approx(0.1 * std::abs(std::sin(std::numbers::pi * (0.05 + 0.1 * i) / 0.4))).margin(1e-7));
    CHECK(at(f, 1, 0) == Approx(at(f, 1, 9)));  // constant along the ridges
  }
  SECTION("spikes") {
    s.type = ShapeType::Spikes;
    s.point = {0.05, 0.05};
    s.spacing = 0.3;
    s.radius = 0.2;
    s.height = 0.5;
    const HeightField f = with_shape(s);
    CHECK(at(f, 0, 0) == Approx(0.5));  // on lattice points
    CHECK(at(f, 3, 6) == Approx(0.5));
    CHECK(at(f, 1, 0) == Approx(0.25));  // d = 0.1
    CHECK(at(f, 2, 0) == Approx(0.25));  // nearest is (0.35, 0.05)
    CHECK(at(f, 1, 1) == Approx(0.5 * (1 - std::sqrt(0.02) / 0.2)));
    CHECK(at(f, 2, 2) == Approx(0.5 * (1 - std::sqrt(0.02) / 0.2)));  // nearest (0.35, 0.35)
  }
  SECTION("noise: deterministic, bounded, bilinear inside a lattice cell, seeded") {
    s.type = ShapeType::Noise;
    s.wavelength = 0.4;
    s.amplitude = 0.2;
    s.seed = 7;
    const HeightField f = with_shape(s);
    CHECK(with_shape(s).height == f.height);
    for (float h : f.height) {
      CHECK(h >= 0.0f);
      CHECK(h <= 0.2f);
    }
    // Centres 0.05 .. 0.35 lie in the lattice cell [0, 0.4): equal steps along x.
    CHECK(at(f, 1, 2) - at(f, 0, 2) == Approx(at(f, 2, 2) - at(f, 1, 2)).margin(1e-6));
    CHECK(at(f, 3, 2) - at(f, 2, 2) == Approx(at(f, 2, 2) - at(f, 1, 2)).margin(1e-6));
    s.seed = 8;
    CHECK(with_shape(s).height != f.height);
    s.wavelength = 0.1;  // the texel size: every texel its own lattice value
    const HeightField g = with_shape(s);
    int distinct = 0;
    for (std::size_t i = 1; i < g.height.size(); ++i) distinct += g.height[i] != g.height[i - 1];
    CHECK(distinct > 90);
  }
}

TEST_CASE("shape heights sum", "[terrain]") {
  Scene s = terrain_scene();
  TerrainShape plane, step;
  plane.type = ShapeType::Plane;
  plane.height = 0.3;
  step.type = ShapeType::Step;
  step.height = 0.25;
  step.point = {0.0, 0.5};
  step.direction = {0.0, 1.0};
  s.terrain.shapes = {plane, step, plane};
  fluid::validate_scene(s);
  const HeightField f = fluid::build_height_field(s);
  CHECK(f.nx == 10);
  CHECK(f.nz == 10);
  CHECK(at(f, 3, 4) == Approx(0.6));
  CHECK(at(f, 3, 5) == Approx(0.85));
  CHECK(fluid::build_height_field(terrain_scene(TerrainSource::None)).empty());
}

TEST_CASE("PNG height maps: 8 and 16 bit, gray with alpha, scale and offset", "[terrain]") {
  const TempDir dir;
  Scene s = terrain_scene(TerrainSource::Png);
  s.terrain.resolution = {0, 0};
  s.terrain.height_scale = 2.0;
  s.terrain.height_offset = -0.5;

  SECTION("8-bit; image row 0 is z = min.z") {
    s.terrain.path = dir.file("h8.png");
    REQUIRE(write_png(s.terrain.path, 3, 2, 8, PNG_COLOR_TYPE_GRAY, {0, 51, 255, 102, 204, 153}));
    fluid::validate_scene(s);
    const HeightField f = fluid::build_height_field(s);
    REQUIRE(f.nx == 3);
    REQUIRE(f.nz == 2);
    const double v[] = {0, 51, 255, 102, 204, 153};
    for (int i = 0; i < 6; ++i) CHECK(f.height[static_cast<std::size_t>(i)] == Approx(-0.5 + 2.0 * v[i] / 255.0));
    CHECK(fluid::sample_height(f, 0.1, 0.1) == Approx(-0.5));  // x = min.x, z = min.z: the first pixel
    CHECK(f.normal.size() == 6);
    s.terrain.resolution = {3, 2};  // given: must match
    CHECK(fluid::build_height_field(s).height == f.height);
    s.terrain.resolution = {2, 3};
    REQUIRE_THROWS_WITH(fluid::build_height_field(s), Contains("resolution") && Contains("3 x 2"));
  }
  SECTION("16-bit") {
    s.terrain.path = dir.file("h16.png");
    REQUIRE(write_png(s.terrain.path, 2, 2, 16, PNG_COLOR_TYPE_GRAY, {0x00, 0x00, 0xFF, 0xFF, 0x12, 0x34, 0x80, 0x01}));
    const HeightField f = fluid::build_height_field(s);
    REQUIRE(f.height.size() == 4);
    const double v[] = {0, 65535, 0x1234, 0x8001};
    for (int i = 0; i < 4; ++i)
      CHECK(f.height[static_cast<std::size_t>(i)] == Approx(-0.5 + 2.0 * v[i] / 65535.0).margin(1e-6));
  }
  SECTION("gray + alpha: the alpha is ignored") {
    s.terrain.path = dir.file("ga.png");
    REQUIRE(write_png(s.terrain.path, 2, 1, 8, PNG_COLOR_TYPE_GRAY_ALPHA, {255, 0, 51, 128}));
    const HeightField f = fluid::build_height_field(s);
    REQUIRE(f.height.size() == 2);
    CHECK(f.height[0] == Approx(1.5));
    CHECK(f.height[1] == Approx(-0.1));
  }
  SECTION("interlaced (Adam7)") {
    s.terrain.path = dir.file("adam7.png");
    std::vector<unsigned char> v(9 * 9);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<unsigned char>(3 * i);
    REQUIRE(write_png(s.terrain.path, 9, 9, 8, PNG_COLOR_TYPE_GRAY, v, true));
    const HeightField f = fluid::build_height_field(s);
    REQUIRE(f.height.size() == v.size());
    for (std::size_t i = 0; i < v.size(); ++i) CHECK(f.height[i] == Approx(-0.5 + 2.0 * v[i] / 255.0));
  }
  SECTION("colour images are rejected") {
    s.terrain.path = dir.file("rgb.png");
    REQUIRE(write_png(s.terrain.path, 1, 1, 8, PNG_COLOR_TYPE_RGB, {10, 20, 30}));
    REQUIRE_THROWS_WITH(fluid::build_height_field(s),
                        Contains("rgb.png") && Contains("colour") && Contains("grayscale"));
  }
  SECTION("a file that is not a PNG") {
    s.terrain.path = dir.file("text.png");
    write_text(s.terrain.path, "not an image at all");
    REQUIRE_THROWS_WITH(fluid::build_height_field(s), Contains("text.png") && Contains("not a PNG"));
  }
  SECTION("a missing file") {
    s.terrain.path = dir.file("missing.png");
    REQUIRE_THROWS_WITH(fluid::build_height_field(s), Contains("missing.png") && Contains("No such file"));
    REQUIRE_THROWS_WITH(fluid::validate_scene(s), Contains("terrain.png.path") && Contains("missing.png"));
  }
}

TEST_CASE("build_height_field rejects zero-size, oversized and out-of-domain maps", "[terrain]") {
  Scene s = terrain_scene();
  TerrainShape plane;
  s.terrain.shapes = {plane};
  s.terrain.resolution = {0, 4};
  REQUIRE_THROWS_WITH(fluid::build_height_field(s), Contains("terrain.resolution") && Contains("zero-size"));
  s.terrain.resolution = {5000, 1};
  REQUIRE_THROWS_WITH(fluid::build_height_field(s), Contains("terrain.resolution") && Contains("4096"));
  s.terrain.resolution = {4, 4};
  s.terrain.min = {-0.1, 0.0};
  REQUIRE_THROWS_WITH(fluid::build_height_field(s), Contains("not inside the domain"));
  s.terrain.min = {0.0, 0.0};
  s.terrain.max = {1.0, 1.5};  // domain z is [0, 1]
  REQUIRE_THROWS_WITH(fluid::build_height_field(s), Contains("not inside the domain"));
  REQUIRE_THROWS_WITH(fluid::validate_scene(s), Contains("terrain.max") && Contains("outside"));
}

TEST_CASE("load_obj reads and triangulates OBJ meshes", "[terrain]") {
  const TempDir dir;
  write_text(dir.file("quad.obj"), kQuadObj);
  const fluid::TriangleMesh quad = fluid::load_obj(dir.file("quad.obj"));
  CHECK(quad.vertices.size() == 4);
  CHECK(quad.vertices[2] == glm::dvec3(1, 1, 1));
  CHECK(quad.triangles.size() == 2);

  write_text(dir.file("tetra.obj"), kTetraObj);
  const fluid::TriangleMesh tetra = fluid::load_obj(dir.file("tetra.obj"));
  CHECK(tetra.vertices.size() == 4);
  REQUIRE(tetra.triangles.size() == 4);
  CHECK(tetra.triangles[0] == glm::uvec3(0, 2, 1));

  REQUIRE_THROWS_WITH(fluid::load_obj(dir.file("none.obj")), Contains("none.obj") && Contains("No such file"));
  write_text(dir.file("points.obj"), "v 0 0 0\nv 1 0 0\n");
  REQUIRE_THROWS_WITH(fluid::load_obj(dir.file("points.obj")), Contains("points.obj") && Contains("no faces"));
  write_text(dir.file("bad.obj"), "v 0 0 0\nv 1 0 0\nv 1 0 1\nf 1 2 9\n");
  REQUIRE_THROWS_WITH(fluid::load_obj(dir.file("bad.obj")), Contains("bad.obj") && Contains("vertex 9"));
}

TEST_CASE("rasterise_mesh of a tilted quad is the analytic plane", "[terrain]") {
  // Dyadic texel centres and slopes: the plane's heights are exact in float, so 1e-9 holds.
  const auto plane = [](double x, double z) { return 0.5 + 0.25 * x - 0.125 * z; };
  const double lo = 4.5 / 16, hi = 11.5 / 16;  // the quad's edges pass through texel centres
  fluid::TriangleMesh m;
  m.vertices = {{lo, plane(lo, lo), lo}, {hi, plane(hi, lo), lo}, {hi, plane(hi, hi), hi}, {lo, plane(lo, hi), hi}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};  // the shared diagonal passes through centres too
  const HeightField f = fluid::rasterise_mesh(m, {0.0, 0.0}, {1.0, 1.0}, {16, 16}, -1.0);
  REQUIRE(f.nx == 16);
  REQUIRE(f.nz == 16);
  for (std::uint32_t k = 0; k < 16; ++k)
    for (std::uint32_t i = 0; i < 16; ++i) {
      const double x = (i + 0.5) / 16, z = (k + 0.5) / 16;
      const bool inside = i >= 4 && i <= 11 && k >= 4 && k <= 11;
      INFO("texel " << i << ", " << k);
      if (inside) CHECK(std::abs(f.height[i + 16 * k] - plane(x, z)) <= 1e-9);
      else CHECK(f.height[i + 16 * k] == -1.0f);
    }
  CHECK(f.normal.empty());  // rasterise_mesh gives heights; build_height_field adds normals
}

TEST_CASE("rasterise_mesh of a pyramid takes the highest surface", "[terrain]") {
  const HeightField f = fluid::rasterise_mesh(pyramid(), {0.0, 0.0}, {1.0, 1.0}, {20, 20}, -0.25);
  for (std::uint32_t k = 0; k < 20; ++k)
    for (std::uint32_t i = 0; i < 20; ++i) {
      const double h = pyramid_height((i + 0.5) / 20, (k + 0.5) / 20);
      INFO("texel " << i << ", " << k);
      CHECK(f.height[i + 20 * k] == Approx(std::isinf(h) ? -0.25 : h).margin(1e-6));
    }
}

TEST_CASE("a mesh terrain is scaled, offset and rasterised over the domain floor", "[terrain]") {
  const TempDir dir;
  std::string obj;
  for (const glm::dvec3& v : pyramid().vertices)
    obj += "v " + std::to_string(v.x) + " " + std::to_string(v.y) + " " + std::to_string(v.z) + "\n";
  obj += "f 1 2 5\nf 2 3 5\nf 3 4 5\nf 4 1 5\nf 1 3 2\nf 1 4 3\n";
  write_text(dir.file("pyramid.obj"), obj);
  Scene s = terrain_scene(TerrainSource::Mesh);
  s.terrain.path = dir.file("pyramid.obj");
  s.terrain.mesh_scale = 0.5;
  s.terrain.mesh_offset = {0.25, 0.1, 0.25};  // the pyramid over [0.3, 0.7]^2, apex at 0.3
  s.terrain.resolution = {20, 20};
  fluid::validate_scene(s);
  const HeightField f = fluid::build_height_field(s);
  REQUIRE(f.normal.size() == 400);
  for (std::uint32_t k = 0; k < 20; ++k)
    for (std::uint32_t i = 0; i < 20; ++i) {
      const double x = (i + 0.5) / 20, z = (k + 0.5) / 20;
      const double h = pyramid_height((x - 0.25) / 0.5, (z - 0.25) / 0.5);
      INFO("texel " << i << ", " << k);
      CHECK(f.height[i + 20 * k] == Approx(std::isinf(h) ? s.domain.min.y : 0.1 + 0.5 * h).margin(1e-6));
    }
  s.terrain.path = dir.file("nope.obj");
  REQUIRE_THROWS_WITH(fluid::build_height_field(s), Contains("nope.obj"));
}

TEST_CASE("every terrain source parses", "[terrain][scene]") {
  const TempDir dir;
  SECTION("shapes, every type and field") {
    json j = base_scene();
    j["terrain"] = json::parse(R"({"min": [0.1, 0.2], "max": [0.9, 1.8], "resolution": [16, 32], "shapes": [
      {"type": "plane", "height": 0.1},
      {"type": "slope", "angle_deg": 20, "point": [0.5, 1], "direction": [0, -1]},
      {"type": "step", "height": 0.2, "point": [0.5, 0.5], "direction": [1, 1]},
      {"type": "pit", "point": [0.4, 0.4], "radius": 0.1, "depth": 0.05},
      {"type": "ridges", "direction": [1, 0], "wavelength": 0.2, "amplitude": 0.03},
      {"type": "spikes", "point": [0, 0], "spacing": 0.25, "radius": 0.05, "height": 0.1},
      {"type": "noise", "wavelength": 0.05, "amplitude": 0.01, "seed": 4000000000}]})");
    const Scene s = parse(j);
    const fluid::TerrainSpec& t = s.terrain;
    CHECK(t.source == TerrainSource::Shapes);
    CHECK(t.min == glm::dvec2(0.1, 0.2));
    CHECK(t.max == glm::dvec2(0.9, 1.8));
    CHECK(t.resolution == glm::uvec2(16, 32));
    REQUIRE(t.shapes.size() == 7);
    CHECK(t.shapes[0].type == ShapeType::Plane);
    CHECK(t.shapes[0].height == 0.1);
    CHECK(t.shapes[1].type == ShapeType::Slope);
    CHECK(t.shapes[1].angle_deg == 20);
    CHECK(t.shapes[1].point == glm::dvec2(0.5, 1));
    CHECK(t.shapes[1].direction == glm::dvec2(0, -1));
    CHECK(t.shapes[2].type == ShapeType::Step);
    CHECK(t.shapes[3].type == ShapeType::Pit);
    CHECK(t.shapes[3].radius == 0.1);
    CHECK(t.shapes[3].depth == 0.05);
    CHECK(t.shapes[4].type == ShapeType::Ridges);
    CHECK(t.shapes[4].wavelength == 0.2);
    CHECK(t.shapes[4].amplitude == 0.03);
    CHECK(t.shapes[5].type == ShapeType::Spikes);
    CHECK(t.shapes[5].spacing == 0.25);
    CHECK(t.shapes[6].type == ShapeType::Noise);
    CHECK(t.shapes[6].seed == 4000000000u);
    const HeightField f = fluid::build_height_field(s);
    CHECK(f.nx == 16);
    CHECK(f.nz == 32);
  }
  SECTION("defaults: extents are the domain's, point and direction optional") {
    json j = base_scene();
    j["terrain"] = json::parse(R"({"resolution": [4, 4], "shapes": [{"type": "step", "height": 0.1}]})");
    const Scene s = parse(j);
    CHECK(s.terrain.min == glm::dvec2(0, 0));
    CHECK(s.terrain.max == glm::dvec2(1, 2));
    CHECK(s.terrain.shapes[0].point == glm::dvec2(0, 0));
    CHECK(s.terrain.shapes[0].direction == glm::dvec2(1, 0));
    CHECK_FALSE(parse(base_scene()).terrain.present());
  }
  SECTION("png, relative to the scene file's folder") {
    fs::create_directories(dir.path / "maps");
    REQUIRE(write_png(dir.file("maps/h.png"), 2, 2, 8, PNG_COLOR_TYPE_GRAY, {0, 255, 255, 0}));
    json j = base_scene();
    j["terrain"] = json::parse(R"({"png": {"path": "maps/h.png", "height_scale": 0.3, "height_offset": -0.1}})");
    write_text(dir.file("scene.json"), j.dump());
    const Scene s = fluid::load_scene(dir.file("scene.json"));
    CHECK(s.terrain.source == TerrainSource::Png);
    CHECK(fs::equivalent(s.terrain.path, dir.path / "maps" / "h.png"));
    CHECK(s.terrain.height_scale == 0.3);
    CHECK(s.terrain.height_offset == -0.1);
    CHECK(s.terrain.resolution == glm::uvec2(0, 0));
    const HeightField f = fluid::build_height_field(s);
    CHECK(f.height[1] == Approx(0.2));
    // JSON text has no folder: relative paths are relative to the current directory.
    j["terrain"]["png"]["path"] = "no_such_dir/h.png";
    REQUIRE_THROWS_WITH(parse(j), Contains("terrain.png.path") && Contains("file not found") &&
                                      Contains((fs::current_path() / "no_such_dir").string()));
  }
  SECTION("mesh") {
    write_text(dir.file("quad.obj"), kQuadObj);
    json j = base_scene();
    j["terrain"] = {
        {"resolution", {8, 8}},
        {"mesh", {{"path", dir.file("quad.obj")}, {"scale", 0.5}, {"offset", {0.1, 0, 0.2}}, {"render", "cpu"}}}};
    Scene s = parse(j);
    CHECK(s.terrain.source == TerrainSource::Mesh);
    CHECK(s.terrain.path == dir.file("quad.obj"));
    CHECK(s.terrain.mesh_scale == 0.5);
    CHECK(s.terrain.mesh_offset == glm::dvec3(0.1, 0, 0.2));
    CHECK_FALSE(s.terrain.gpu_render);
    j["terrain"]["mesh"].erase("render");
    CHECK(parse(j).terrain.gpu_render);
    j["terrain"]["mesh"]["render"] = "vulkan";
    REQUIRE_THROWS_WITH(parse(j), Contains("terrain.mesh.render") && Contains("\"gpu\" or \"cpu\""));
  }
}

TEST_CASE("the plan holds the terrain's maps as 2D textures read through one point sampler", "[terrain][plan]") {
  using fluid::Access;
  using fluid::BufferDesc;
  using fluid::ResourceId;
  using fluid::ResourceKind;
  using fluid::TexelFormat;
  Scene scene = fluid::test::rough_ground_scene();
  scene.terrain.resolution = {48, 20};  // not square: width = nx, height = nz
  const fluid::Plan plan = fluid::build_plan(scene, 64);
  REQUIRE(plan.terrain.nx == 48);
  REQUIRE(plan.terrain.nz == 20);
  const BufferDesc& heights = plan.buffer(ResourceId::Heights);
  CHECK(heights.kind == ResourceKind::Texture2D);
  CHECK(heights.width == 48);
  CHECK(heights.height == 20);
  CHECK(heights.format == TexelFormat::R32Float);
  CHECK(heights.element_size == 4);
  CHECK(heights.bytes() == 48u * 20u * 4u);
  const BufferDesc& normals = plan.buffer(ResourceId::Normals);
  CHECK(normals.kind == ResourceKind::Texture2D);
  CHECK(normals.width == 48);
  CHECK(normals.height == 20);
  CHECK(normals.format == TexelFormat::R32G32B32A32Float);
  CHECK(normals.bytes() == 48u * 20u * 16u);
  CHECK(std::string(fluid::format_name(heights.format)) == "R32_FLOAT");
  CHECK(std::string(fluid::format_name(normals.format)) == "R32G32B32A32_FLOAT");
  const BufferDesc& sampler = plan.buffer(ResourceId::TerrainSampler);
  CHECK(sampler.kind == ResourceKind::Sampler);
  CHECK(sampler.bytes() == 0);
  CHECK_FALSE(heights.is_buffer());
  CHECK_FALSE(sampler.is_buffer());
  // The device memory is the buffers' and the textures' bytes.
  std::uint64_t total = 0;
  for (const BufferDesc& b : plan.buffers) total += b.bytes();
  CHECK(plan.device_bytes() == total);
  CHECK(total > heights.bytes() + normals.bytes());

  // Every pass that reads the maps binds both textures and the sampler at their slots, sampled;
  // nothing else is sampled, and nothing binds the maps any other way.
  std::size_t readers = 0;
  for (const fluid::PassDesc& pass : plan.passes) {
    INFO("pass " << pass.name);
    std::map<ResourceId, std::uint32_t> sampled;
    for (const fluid::Binding& b : pass.bindings) {
      const ResourceKind kind = plan.buffer(b.buffer).kind;
      CHECK((b.access == Access::Sampled) == (kind == ResourceKind::Texture2D || kind == ResourceKind::Sampler));
      if (b.access == Access::Sampled) sampled[b.buffer] = b.slot;
    }
    if (sampled.empty()) continue;
    ++readers;
    CHECK(sampled == std::map<ResourceId, std::uint32_t>{{ResourceId::Heights, FLUID_SLOT_HEIGHTS},
                                                         {ResourceId::Normals, FLUID_SLOT_NORMALS},
                                                         {ResourceId::TerrainSampler, FLUID_SLOT_TERRAIN_SAMPLER}});
  }
  CHECK(readers == 1);  // terrain_collision (density and forces see the ground as boundary samples)
  CHECK(FLUID_SLOT_HEIGHTS == 12);
  CHECK(FLUID_SLOT_NORMALS == 13);
  CHECK(FLUID_SLOT_TERRAIN_SAMPLER == FLUID_SAMPLER_SLOT_BASE + FLUID_SAMPLER_TERRAIN);  // HLSL s0

  // Without a terrain: neither texture nor the sampler, and no pass samples anything.
  const fluid::Plan plain = fluid::build_plan(fluid::test::small_dam_break(), 64);
  for (const BufferDesc& b : plain.buffers) CHECK(b.is_buffer());
  for (ResourceId id : {ResourceId::Heights, ResourceId::Normals, ResourceId::TerrainSampler})
    CHECK_THROWS_AS(plain.buffer(id), std::logic_error);
  for (const fluid::PassDesc& pass : plain.passes)
    for (const fluid::Binding& b : pass.bindings) CHECK(b.access != Access::Sampled);
}
