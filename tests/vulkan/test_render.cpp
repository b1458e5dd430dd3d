// test_render.cpp - the scene renderer (scene_render.h) on the Vulkan graphics pipeline: a fixed
// scene against a stored reference picture, what is where in the picture, the toggles, and the
// errors. The validation layer is on throughout and must print nothing.
//
// The reference, tests/data/render_reference.png, is made by the renderer itself; after a
// deliberate change to the drawing, regenerate it with
//   FLUID_UPDATE_REFERENCE=1 ./build/tests/fluid_tests_vulkan "[render]"
// and look at it before committing it.
#include "fluid/camera.h"
#include "fluid/image.h"
#include "fluid/plan.h"
#include "fluid/policy.h"
#include "fluid/scene_render.h"
#include "fluid/surface.h"
#include "fluid/terrain.h"
#include "fluid/vulkan_backend.h"
#include "fluid/vulkan_context.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

using namespace fluid;

namespace {

VulkanOptions validated() {
  VulkanOptions o;
  o.validation = true;
  return o;
}

void require_no_messages(const SceneRenderer& r) {
  const auto messages = r.validation_messages();
  for (const auto& m : messages) UNSCOPED_INFO(m);
  REQUIRE(messages.empty());
}

// A block of liquid on a ridged terrain in a small box; the liquid's top is rippled and its
// particles move faster towards +x, so that shading, the surface and the speed ramp all show.
struct FixedScene {
  Scene scene;
  HeightField terrain;
  std::vector<Particle> particles;
  SurfaceMesh surface;
};

FixedScene fixed_scene() {
  FixedScene f;
  Scene& s = f.scene;
  s.name = "render_test";
  s.domain = {{0.0, 0.0, 0.0}, {0.6, 0.4, 0.3}};
  s.fluid.spacing = 0.02;
  s.blocks = {{{0.0, 0.04, 0.0}, {0.2, 0.24, 0.3}}};
  s.time.dt = 1e-4;
  s.terrain.source = TerrainSource::Shapes;
  s.terrain.min = {0.0, 0.0};
  s.terrain.max = {0.6, 0.3};
  s.terrain.resolution = {120, 60};
  TerrainShape plane;
  plane.type = ShapeType::Plane;
  plane.height = 0.02;
  TerrainShape ridges;
  ridges.type = ShapeType::Ridges;
  ridges.direction = {1.0, 0.3};
  ridges.wavelength = 0.12;
  ridges.amplitude = 0.012;
  s.terrain.shapes = {plane, ridges};
  s.render.width = 320;
  s.render.height = 180;
  validate_scene(s);
  f.terrain = build_height_field(s);
  f.particles = seed_particles(s);
  for (Particle& p : f.particles) {
    if (p.position.y > 0.2) p.position.y += 0.012 * std::sin(31.0 * p.position.x) * std::cos(21.0 * p.position.z);
    p.velocity = {12.0 * p.position.x, 0.0, 0.0};
  }
  f.surface = extract_surface(s, f.particles);
  return f;
}

struct Diff {
  double mean = 0.0;           // mean absolute difference per channel, in 1/255
  double over_fraction = 0.0;  // pixels with a channel off by more than 16/255
  Image amplified;             // |a - b| x 8 per channel, opaque
};

Diff compare(const Image& a, const Image& b) {
  Diff d;
  d.amplified.width = a.width;
  d.amplified.height = a.height;
  d.amplified.rgba.resize(a.rgba.size());
  double sum = 0.0;
  std::size_t over = 0;
  for (std::size_t p = 0; p < a.rgba.size(); p += 4) {
    int worst = 0;
    for (std::size_t c = 0; c < 3; ++c) {
      const int diff = std::abs(int(a.rgba[p + c]) - int(b.rgba[p + c]));
      sum += diff;
      worst = std::max(worst, diff);
      d.amplified.rgba[p + c] = static_cast<std::uint8_t>(std::min(255, 8 * diff));
    }
    d.amplified.rgba[p + 3] = 255;
    if (worst > 16) ++over;
  }
  const double pixels = static_cast<double>(a.rgba.size() / 4);
  d.mean = sum / (3.0 * pixels);
  d.over_fraction = static_cast<double>(over) / pixels;
  return d;
}

bool blueish(const std::uint8_t* p) { return p[2] > p[0] + 40 && p[2] > p[1] + 10; }

bool is_background(const std::uint8_t* p) {
  // scene_draw.h's kBackground: (0.80, 0.85, 0.90) in UNORM.
  return std::abs(p[0] - 204) <= 1 && std::abs(p[1] - 217) <= 1 && std::abs(p[2] - 230) <= 1 && p[3] == 255;
}

const std::uint8_t* at(const Image& img, const Projected& q) {
  return img.pixel(static_cast<std::uint32_t>(q.x), static_cast<std::uint32_t>(q.y));
}

}  // namespace

TEST_CASE("a fixed scene renders like its reference picture", "[vulkan][render]") {
  const FixedScene f = fixed_scene();
  SceneRenderer r(f.scene.render.width, f.scene.render.height, validated());
  const Image img = r.render(scene_render_input(f.scene, &f.terrain, &f.surface, &f.particles));
  REQUIRE(img.width == 320);
  REQUIRE(img.height == 180);
  REQUIRE(img.rgba.size() == std::size_t{320} * 180 * 4);
  require_no_messages(r);

  const std::string reference = std::string(FLUID_SOURCE_DIR) + "/tests/data/render_reference.png";
  const char* update = std::getenv("FLUID_UPDATE_REFERENCE");
  if (update && std::string(update) == "1") {
    write_png(reference, img);
    WARN("wrote " << reference << " (FLUID_UPDATE_REFERENCE=1): look at it before committing it");
    return;
  }
  REQUIRE(std::filesystem::exists(reference));
  const Image ref = read_png(reference);
  REQUIRE(ref.width == img.width);
  REQUIRE(ref.height == img.height);
  const Diff d = compare(img, ref);
  // Rasterisers may differ in coverage at edges and in rounding: allowed are a mean of 2/255 per
  // channel and 1% of pixels off by more than 16/255.
  const bool ok = d.mean < 2.0 && d.over_fraction < 0.01;
  if (!ok) {
    const std::filesystem::path out = std::filesystem::path(FLUID_TEST_OUTPUT_DIR);
    std::filesystem::create_directories(out);
    write_png((out / "render_actual.png").string(), img);
    write_png((out / "render_diff.png").string(), d.amplified);
    UNSCOPED_INFO("the picture differs from " << reference << "; written: " << (out / "render_actual.png").string()
                                              << " and " << (out / "render_diff.png").string()
                                              << " (|difference| x 8); regenerate with FLUID_UPDATE_REFERENCE=1");
  }
  INFO("mean difference " << d.mean << "/255 per channel, " << 100.0 * d.over_fraction
                          << "% of pixels off by > 16/255");
  CHECK(ok);
}

TEST_CASE("the picture shows the liquid where it is, and the background around the domain", "[vulkan][render]") {
  const FixedScene f = fixed_scene();
  SceneRenderer r(f.scene.render.width, f.scene.render.height, validated());
  RenderInput in = scene_render_input(f.scene, &f.terrain, &f.surface, &f.particles);
  const double w = r.width(), h = r.height();
  // The middle of the block's front face (z = 0.3 is the domain's front wall, facing the camera)
  // and the middle of its top; and terrain in front of the block's far side.
  const Projected front = project(in.camera, in.domain, w, h, {0.1, 0.14, 0.3});
  const Projected top = project(in.camera, in.domain, w, h, {0.1, 0.25, 0.15});
  const Projected ground = project(in.camera, in.domain, w, h, {0.45, 0.02, 0.15});
  const Projected under = project(in.camera, in.domain, w, h, {0.1, sample_height(f.terrain, 0.1, 0.15), 0.15});

  const Image all = r.render(in);
  INFO("front pixel " << int(at(all, front)[0]) << ", " << int(at(all, front)[1]) << ", " << int(at(all, front)[2]));
  CHECK(blueish(at(all, front)));
  CHECK(blueish(at(all, top)));
  CHECK(blueish(at(all, under)));  // the ground under the block is hidden by the liquid
  CHECK_FALSE(blueish(at(all, ground)));
  CHECK_FALSE(is_background(at(all, ground)));
  // The default camera keeps the domain inside the middle 90%: the border is background.
  for (std::uint32_t x = 0; x < all.width; ++x) {
    REQUIRE(is_background(all.pixel(x, 0)));
    REQUIRE(is_background(all.pixel(x, all.height - 1)));
  }
  for (std::uint32_t y = 0; y < all.height; ++y) {
    REQUIRE(is_background(all.pixel(0, y)));
    REQUIRE(is_background(all.pixel(all.width - 1, y)));
  }
  std::size_t blue = 0;
  for (std::uint32_t y = 0; y < all.height; ++y)
    for (std::uint32_t x = 0; x < all.width; ++x) blue += blueish(all.pixel(x, y)) ? 1 : 0;
  CHECK(blue > all.rgba.size() / 4 / 50);  // the block is a good part of the picture

  SECTION("without the surface, the ground shows through where the liquid was") {
    in.show_surface = false;
    const Image none = r.render(in);
    CHECK_FALSE(blueish(at(none, under)));
    CHECK_FALSE(is_background(at(none, under)));  // the terrain under the block
  }
  SECTION("the particles alone, coloured by speed: slow ones blue, fast ones red") {
    in.show_surface = false;
    in.show_particles = true;
    in.speed_max = 12.0 * 0.2;  // the block's fastest particle is at the ramp's red end
    const Image parts = r.render(in);
    const Projected slow = project(in.camera, in.domain, w, h, {0.01, 0.23, 0.29});
    const Projected fast = project(in.camera, in.domain, w, h, {0.19, 0.23, 0.29});
    const std::uint8_t* s = at(parts, slow);
    const std::uint8_t* q = at(parts, fast);
    INFO("slow " << int(s[0]) << ", " << int(s[1]) << ", " << int(s[2]) << "; fast " << int(q[0]) << ", " << int(q[1])
                 << ", " << int(q[2]));
    CHECK(s[2] > s[0] + 40);
    CHECK(q[0] > q[2] + 40);
  }
  SECTION("without the terrain, the floor: flat and lower") {
    in.show_terrain = false;
    const Image floor = r.render(in);
    CHECK_FALSE(is_background(at(floor, ground)));
    CHECK(blueish(at(floor, front)));
  }
  require_no_messages(r);
}

TEST_CASE("the liquid drawn from a Vulkan backend's own buffers is the picture of its read-back mesh",
          "[vulkan][render]") {
  // One device for both (one VulkanContext): the simulation's vertex, index and particle buffers
  // are drawn where they are, without a readback, beside the same mesh and particles read back.
  const FixedScene f = fixed_scene();
  VulkanContextOptions co;
  co.validation = true;
  VulkanOptions vo;
  vo.context = std::make_shared<VulkanContext>(co);
  PlanOptions po;
  po.surface = true;
  VulkanBackend vk(build_plan(f.scene, static_cast<std::uint32_t>(f.particles.size()), f.terrain, po), vo);
  vk.set_state(initial_state(f.particles));
  SceneRenderer r(f.scene.render.width, f.scene.render.height, vo);
  REQUIRE(vk.has_device_buffers());
  const SurfaceMesh mesh = vk.extract_surface();  // (grows the mesh buffers if it must, once)
  const std::vector<Particle> particles = vk.snapshot().particles;
  const Backend::DeviceBuffers on_gpu = vk.surface_on_device();
  REQUIRE(on_gpu.index_count == 3 * mesh.triangles.size());
  REQUIRE(on_gpu.vertex_count == mesh.positions.size());
  REQUIRE(on_gpu.particle_count == f.particles.size());
  RenderInput host = scene_render_input(f.scene, &f.terrain, &mesh, &particles);
  RenderInput device = scene_render_input(f.scene, &f.terrain, nullptr, nullptr);
  device.device = &on_gpu;
  for (const bool show_particles : {false, true}) {
    DYNAMIC_SECTION((show_particles ? "the particles" : "the surface")) {
      host.show_surface = device.show_surface = !show_particles;
      host.show_particles = device.show_particles = show_particles;
      const Image a = r.render(host), b = r.render(device);
      const Diff d = compare(a, b);
      std::size_t blue = 0;
      for (std::uint32_t y = 0; y < b.height; ++y)
        for (std::uint32_t x = 0; x < b.width; ++x) blue += blueish(b.pixel(x, y)) ? 1 : 0;
      INFO("mean difference " << d.mean << "/255 per channel, " << 100.0 * d.over_fraction
                              << "% of pixels off by > 16/255; " << blue << " blue pixels");
      CHECK(blue > b.rgba.size() / 4 / 100);  // the liquid is there
      // World coordinates on the device, coordinates about the domain's centre from the host:
      // float rounding moves an edge pixel at most.
      CHECK(d.mean <= 0.5);
      CHECK(d.over_fraction <= 0.005);
    }
  }
  require_no_messages(r);
  CHECK(vk.validation_messages().empty());
}

TEST_CASE("the renderer rejects bad meshes and sizes clearly", "[vulkan][render]") {
  CHECK_THROWS_AS(SceneRenderer(0, 10, validated()), std::invalid_argument);
  CHECK_THROWS_AS(SceneRenderer(1u << 20, 16, validated()), DeviceCapacityError);
  SceneRenderer r(32, 32, validated());
  const FixedScene f = fixed_scene();
  RenderInput in = scene_render_input(f.scene, nullptr, nullptr, nullptr);
  SurfaceMesh bad;
  bad.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  bad.normals = bad.positions;
  bad.triangles = {{0, 1, 3}};
  in.surface = &bad;
  CHECK_THROWS_WITH(r.render(in), Catch::Contains("out of range"));
  bad.triangles = {{0, 1, 2}};
  bad.normals.pop_back();
  CHECK_THROWS_WITH(r.render(in), Catch::Contains("normals"));
  in.surface = nullptr;
  in.light = {0.0, 0.0, 0.0};
  CHECK_THROWS_WITH(r.render(in), Catch::Contains("light direction"));
  in.light = {0.0, 1.0, 0.0};  // straight down is allowed
  // Nothing at all: the floor and the box.
  const Image empty = r.render(in);
  CHECK(empty.width == 32);
  require_no_messages(r);
}

namespace {

// A closed box of liquid: six faces of four vertices with the faces' outward normals,
// counter-clockwise seen from outside.
SurfaceMesh box_mesh(const glm::dvec3& lo, const glm::dvec3& hi) {
  SurfaceMesh m;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      glm::dvec3 n(0.0);
      n[axis] = side ? 1.0 : -1.0;
      const auto base = static_cast<std::uint32_t>(m.positions.size());
      for (int c = 0; c < 4; ++c) {
        glm::dvec3 p;
        p[axis] = side ? hi[axis] : lo[axis];
        p[u] = (c == 1 || c == 2) ? hi[u] : lo[u];
        p[v] = (c >= 2) ? hi[v] : lo[v];
        m.positions.push_back(p);
        m.normals.push_back(n);
      }
      // (u, v) then (u x v) = +axis: counter-clockwise from outside on the + side.
      if (side) m.triangles.insert(m.triangles.end(), {{base, base + 1, base + 2}, {base, base + 2, base + 3}});
      else m.triangles.insert(m.triangles.end(), {{base, base + 2, base + 1}, {base, base + 3, base + 2}});
    }
  return m;
}

// Mean linear-ish brightness (0-1) of the (2r+1)^2 pixels around a projected point.
double brightness(const Image& img, const Projected& q, int r = 1) {
  double sum = 0.0;
  int n = 0;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      const std::uint8_t* p = img.pixel(static_cast<std::uint32_t>(q.x + dx), static_cast<std::uint32_t>(q.y + dy));
      sum += (0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]) / 255.0;
      ++n;
    }
  return sum / n;
}

double colour_distance(const std::uint8_t* a, const std::uint8_t* b) {
  double s = 0.0;
  for (int c = 0; c < 3; ++c) s += (double(a[c]) - double(b[c])) * (double(a[c]) - double(b[c]));
  return std::sqrt(s);
}

}  // namespace

TEST_CASE("the terrain's shading shows a curb and a ditch against the road", "[vulkan][render]") {
  // A road at 0.10 m, a 5 cm curb on its far side (z > 0.7) and an 8 cm ditch on its near side
  // (z < 0.2), seen from the near side as road_spill is.
  Scene s;
  s.name = "curb_and_ditch";
  s.domain = {{0.0, 0.0, 0.0}, {1.0, 0.5, 1.0}};
  s.fluid.spacing = 0.02;
  s.blocks = {{{0.4, 0.12, 0.4}, {0.5, 0.2, 0.5}}};
  s.terrain.source = TerrainSource::Shapes;
  s.terrain.min = {0.0, 0.0};
  s.terrain.max = {1.0, 1.0};
  s.terrain.resolution = {128, 128};
  TerrainShape paving, curb, ditch;
  paving.type = ShapeType::Plane;
  paving.height = 0.1;
  curb.type = ShapeType::Step;
  curb.point = {0.0, 0.7};
  curb.direction = {0.0, 1.0};
  curb.height = 0.05;
  ditch.type = ShapeType::Step;
  ditch.point = {0.0, 0.2};
  ditch.direction = {0.0, -1.0};
  ditch.height = -0.08;
  s.terrain.shapes = {paving, curb, ditch};
  s.render.width = 480;
  s.render.height = 320;
  s.render.camera_position = glm::dvec3(0.5, 0.9, -0.6);
  s.render.camera_target = glm::dvec3(0.5, 0.1, 0.45);
  validate_scene(s);
  const HeightField terrain = build_height_field(s);
  SceneRenderer r(s.render.width, s.render.height, validated());
  RenderInput in = scene_render_input(s, &terrain, nullptr, nullptr);
  in.show_box = false;
  const Image img = r.render(in);
  require_no_messages(r);
  const double w = r.width(), h = r.height();
  // The road between the two; the curb's face (from 0.10 to 0.15 m at z = 0.7) and the ditch's
  // far bank (from 0.02 to 0.10 m at z = 0.2) at their middles, a few millimetres in front.
  const double road = brightness(img, project(in.camera, in.domain, w, h, {0.5, 0.1, 0.45}));
  const double curb_face = brightness(img, project(in.camera, in.domain, w, h, {0.5, 0.125, 0.69}), 0);
  const double bank = brightness(img, project(in.camera, in.domain, w, h, {0.5, 0.06, 0.195}), 0);
  INFO("brightness: road " << road << ", curb's face " << curb_face << ", ditch's bank " << bank);
  // The faces are concrete, the road asphalt: at least 0.15 apart in displayed brightness.
  CHECK(std::abs(curb_face - road) > 0.15);
  CHECK(std::abs(bank - road) > 0.15);
}

TEST_CASE("the liquid's shadow falls on the ground away from the light, and shallow water shows the ground",
          "[vulkan][render]") {
  Scene s;
  s.name = "shadow_and_depth";
  s.domain = {{0.0, 0.0, 0.0}, {1.0, 0.6, 1.0}};
  s.fluid.spacing = 0.02;
  s.blocks = {{{0.4, 0.0, 0.4}, {0.5, 0.1, 0.5}}};
  s.render.width = 400;
  s.render.height = 300;
  s.render.camera_position = glm::dvec3(0.5, 1.4, 1.6);
  s.render.camera_target = glm::dvec3(0.5, 0.0, 0.5);
  validate_scene(s);
  SceneRenderer r(s.render.width, s.render.height, validated());
  RenderInput in = scene_render_input(s, nullptr, nullptr, nullptr);
  in.show_box = false;
  const double w = r.width(), h = r.height();
  const glm::dvec3 sun = glm::normalize(in.light);
  REQUIRE(sun.y > 0.5);

  SECTION("a block of liquid in the air shades the floor where the light through it lands") {
    // A 10 cm cube of liquid 0.3 m above the floor's middle; its shadow's middle is where the
    // line from its centre away from the sun meets the floor; the lit floor as far to the side.
    const glm::dvec3 centre(0.5, 0.35, 0.5);
    const SurfaceMesh cube = box_mesh(centre - 0.05, centre + 0.05);
    const glm::dvec3 shadow = centre - sun * (centre.y / sun.y);
    const glm::dvec3 lit = shadow + glm::dvec3(0.3 * (shadow.x < 0.5 ? 1.0 : -1.0), 0.0, 0.0);
    REQUIRE(shadow.x > 0.05);
    REQUIRE(shadow.x < 0.95);
    REQUIRE(shadow.z > 0.05);
    REQUIRE(shadow.z < 0.95);
    const Image bare = r.render(in);
    in.surface = &cube;
    const Image shaded = r.render(in);
    require_no_messages(r);
    const Projected ps = project(in.camera, in.domain, w, h, shadow), pl = project(in.camera, in.domain, w, h, lit);
    const double in_shadow = brightness(shaded, ps, 2), lit_floor = brightness(shaded, pl, 2);
    const double bare_shadow = brightness(bare, ps, 2), bare_lit = brightness(bare, pl, 2);
    INFO("floor brightness without the liquid: " << bare_shadow << " and " << bare_lit << "; with it, under its shadow "
                                                 << in_shadow << ", beside " << lit_floor);
    // The same floor without liquid: one brightness (the checks aside).
    CHECK(std::abs(bare_shadow - bare_lit) < 0.05);
    // The shadow at most 80% as bright as the lit floor; the lit floor as it was.
    CHECK(in_shadow < 0.8 * lit_floor);
    CHECK(std::abs(lit_floor - bare_lit) < 0.02);
  }
  SECTION("water a centimetre deep lets the floor's colour through; 15 cm hides it in its own blue") {
    const glm::dvec3 top_middle(0.5, 0.0, 0.5);
    const Projected p = project(in.camera, in.domain, w, h, top_middle);
    const Image bare = r.render(in);
    const SurfaceMesh shallow = box_mesh({0.2, -0.001, 0.2}, {0.8, 0.01, 0.8});
    const SurfaceMesh deep = box_mesh({0.2, -0.001, 0.2}, {0.8, 0.15, 0.8});
    in.surface = &shallow;
    const Image thin = r.render(in);
    in.surface = &deep;
    const Image thick = r.render(in);
    require_no_messages(r);
    // The top's middle, where the view meets each slab's top face: a little further from the
    // camera than the floor's point for the deep one, the same pixel's neighbourhood.
    const Projected pt = project(in.camera, in.domain, w, h, {0.5, 0.01, 0.5});
    const Projected pd = project(in.camera, in.domain, w, h, {0.5, 0.15, 0.5});
    const std::uint8_t* ground = at(bare, p);
    const double d_thin = colour_distance(at(thin, pt), ground), d_thick = colour_distance(at(thick, pd), ground);
    INFO("floor " << int(ground[0]) << ", " << int(ground[1]) << ", " << int(ground[2]) << "; 1 cm of water "
                  << int(at(thin, pt)[0]) << ", " << int(at(thin, pt)[1]) << ", " << int(at(thin, pt)[2]) << "; 15 cm "
                  << int(at(thick, pd)[0]) << ", " << int(at(thick, pd)[1]) << ", " << int(at(thick, pd)[2]));
    CHECK(d_thin > 3.0);            // tinted: the water is there
    CHECK(d_thin < 0.4 * d_thick);  // but the floor shows through
    CHECK(blueish(at(thick, pd)));  // the deep water is the body's blue
    CHECK_FALSE(blueish(at(thin, pt)));
  }
}

#ifndef _WIN32
TEST_CASE("the renderer without a Vulkan driver says what to do", "[vulkan][render]") {
  const char* icd = std::getenv("VK_ICD_FILENAMES");
  const char* drivers = std::getenv("VK_DRIVER_FILES");
  const std::string saved_icd = icd ? icd : "", saved_drivers = drivers ? drivers : "";
  setenv("VK_ICD_FILENAMES", "/nonexistent/icd.json", 1);
  setenv("VK_DRIVER_FILES", "/nonexistent/icd.json", 1);
  bool threw = false;
  try {
    SceneRenderer r(64, 64);
  } catch (const NoVulkanDeviceError& e) {
    threw = true;
    // A library error: what to install, no command-line advice (fluidsim adds its --render line).
    CHECK_THAT(std::string(e.what()), Catch::Contains("mesa-vulkan-drivers") && !Catch::Contains("--render"));
  }
  if (icd) setenv("VK_ICD_FILENAMES", saved_icd.c_str(), 1);
  else unsetenv("VK_ICD_FILENAMES");
  if (drivers) setenv("VK_DRIVER_FILES", saved_drivers.c_str(), 1);
  else unsetenv("VK_DRIVER_FILES");
  CHECK(threw);
}
#endif
