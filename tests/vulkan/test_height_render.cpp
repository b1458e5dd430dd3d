// The GPU height-map render (an orthographic depth-only draw) against analytic surfaces and
// against the CPU rasteriser fluid::rasterise_mesh. The validation layer is on throughout and
// must print nothing.
//
// Every mesh here has its vertices on a quarter-texel grid (exact in float, and on the device's
// sub-pixel grid, which has at least 4 bits), so the GPU's vertex snapping moves no edge and the
// two rasterisers decide coverage on the same edges.
#include "fluid/height_render.h"
#include "fluid/policy.h"
#include "fluid/terrain.h"
#include "test_util.h"
#include "vk_util.h"

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

using namespace fluid;

namespace {

VulkanOptions validated() {
  VulkanOptions o;
  o.validation = true;
  return o;
}

void require_no_messages(const std::vector<std::string>& messages) {
  for (const auto& m : messages) UNSCOPED_INFO(m);
  REQUIRE(messages.empty());
}

// One box for every case: nx != nz and texels of different widths (1/32 along x, 1/16 along z),
// away from the origin, so that a swapped axis, a flipped row order or a half-texel shift shows.
const glm::dvec2 kMin{-1.0, -0.5}, kMax{2.0, 1.5};
const glm::uvec2 kRes{96, 32};

glm::dvec2 centre(const HeightField& f, std::uint32_t i, std::uint32_t k) {
  return f.min + f.texel() * (glm::dvec2(i, k) + 0.5);
}

double segment_distance(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  const glm::dvec2 ab = b - a;
  const double t = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
  return glm::length(p - (a + t * ab));
}

// Distance, seen from above, from p to the nearest edge of any triangle.
double edge_distance(const TriangleMesh& m, glm::dvec2 p) {
  double d = HUGE_VAL;
  for (const auto& t : m.triangles)
    for (int e = 0; e < 3; ++e) {
      const glm::dvec3 &a = m.vertices[t[e]], &b = m.vertices[t[(e + 1) % 3]];
      d = std::min(d, segment_distance(p, {a.x, a.z}, {b.x, b.z}));
    }
  return d;
}

// A square pyramid: base [-0.25, 1.25]^2 at y = 0, apex 1 high over (0.5, 0.5). Two sides are
// wound the other way round, and the downward-facing base lies under the sides: both windings
// must draw and the highest surface must win.
TriangleMesh pyramid() {
  TriangleMesh m;
  m.vertices = {{-0.25, 0.0, -0.25}, {1.25, 0.0, -0.25}, {1.25, 0.0, 1.25}, {-0.25, 0.0, 1.25}, {0.5, 1.0, 0.5}};
  m.triangles = {{0, 1, 4}, {4, 2, 1}, {2, 3, 4}, {4, 0, 3}, {0, 2, 1}, {0, 3, 2}};
  return m;
}

}  // namespace

TEST_CASE("a tilted plane renders to its analytic heights", "[vulkan][height_render]") {
  // H = 0.2 + 0.3 x - 0.2 z over a quad larger than the box, so that every texel is covered;
  // the two triangles have opposite windings.
  const auto plane = [](double x, double z) { return 0.2 + 0.3 * x - 0.2 * z; };
  TriangleMesh m;
  const std::array<glm::dvec2, 4> corners{{{-1.25, -0.75}, {2.25, -0.75}, {2.25, 1.75}, {-1.25, 1.75}}};
  for (const glm::dvec2 c : corners) m.vertices.push_back({c.x, plane(c.x, c.y), c.y});
  m.triangles = {{0, 1, 2}, {0, 3, 2}};
  const double floor = -1.0, top = 1.5;

  std::vector<std::string> messages;
  const HeightField f = render_height_field_vulkan(m, kMin, kMax, kRes, floor, top, validated(), &messages);
  REQUIRE(f.nx == kRes.x);
  REQUIRE(f.nz == kRes.y);
  REQUIRE(f.height.size() == std::size_t{kRes.x} * kRes.y);
  REQUIRE(f.normal.size() == f.height.size());

  // The bound asked of the render: one texel's worth of height change. Rasterisation samples at
  // pixel centres, which must be the texel centres; depth is float. A half-texel shift of the
  // sampling would use half of it, so the measured error is also held to the float bound,
  // 1e-4 (top - floor) (depth and vertices in float: ~1e-7 relative, a few roundings).
  const double texel_worth = 0.3 * f.texel().x + 0.2 * f.texel().y;
  double worst = 0.0;
  for (std::uint32_t k = 0; k < f.nz; ++k)
    for (std::uint32_t i = 0; i < f.nx; ++i) {
      const glm::dvec2 p = centre(f, i, k);
      const double err = std::abs(f.height[i + f.nx * k] - plane(p.x, p.y));
      worst = std::max(worst, err);
      REQUIRE(err <= texel_worth);
    }
  INFO("largest error " << worst << " (one texel's worth: " << texel_worth << ")");
  CHECK(worst <= 1e-4 * (top - floor));

  // compute_normals on a plane: its normal everywhere, to float rounding.
  const glm::dvec3 n = glm::normalize(glm::dvec3(-0.3, 1.0, 0.2));
  for (const auto& v : f.normal) REQUIRE(glm::length(glm::dvec3(v) - n) < 1e-3);
  require_no_messages(messages);
}

TEST_CASE("a pyramid and a tetrahedron render like the analytic surface and like the CPU rasteriser",
          "[vulkan][height_render]") {
  const double floor = -0.5, top = 1.5;
  TriangleMesh m;
  std::function<double(glm::dvec2)> analytic;  // NaN off the footprint (closed)
  double slope = 0.0;                          // steepest |grad H|
  std::size_t expect_near_edge = 0;
  SECTION("pyramid") {
    m = pyramid();
    analytic = [](glm::dvec2 p) {
      const double r = std::max(std::abs(p.x - 0.5), std::abs(p.y - 0.5));
      return r <= 0.75 ? 1.0 - r / 0.75 : NAN;
    };
    slope = 1.0 / 0.75;
  }
  SECTION("tetrahedron") {
    // Vertices on texel centres, so that its edges run through texel centres (every 10th texel
    // along AB, for one): coverage there is up to each rasteriser's rule.
    const auto at = [](double i, double k, double y) { return glm::dvec3(-1.0 + i / 32.0, y, -0.5 + k / 16.0); };
    m.vertices = {at(20.5, 3.5, 0.1), at(80.5, 9.5, 0.1), at(40.5, 29.5, 0.1), at(50.5, 14.5, 1.2)};
    m.triangles = {{0, 1, 3}, {2, 1, 3}, {2, 0, 3}, {0, 1, 2}};
    // A convex solid: its top is the lowest of the upper faces' planes, over the base triangle.
    const TriangleMesh mesh = m;
    analytic = [mesh](glm::dvec2 p) {
      const auto flat = [&](std::uint32_t v) { return glm::dvec2(mesh.vertices[v].x, mesh.vertices[v].z); };
      const auto cross = [](glm::dvec2 u, glm::dvec2 v) { return u.x * v.y - u.y * v.x; };
      const glm::dvec2 a = flat(0), b = flat(1), c = flat(2);
      const double area = cross(b - a, c - a);
      if (cross(b - p, c - p) / area < -1e-12 || cross(c - p, a - p) / area < -1e-12 ||
          cross(a - p, b - p) / area < -1e-12)
        return static_cast<double>(NAN);
      double h = HUGE_VAL;
      for (std::size_t t = 0; t < 3; ++t) {
        const glm::dvec3 &u = mesh.vertices[mesh.triangles[t].x], &v = mesh.vertices[mesh.triangles[t].y],
                         &w = mesh.vertices[mesh.triangles[t].z];
        const glm::dvec3 n = glm::cross(v - u, w - u);
        h = std::min(h, u.y - (n.x * (p.x - u.x) + n.z * (p.y - u.z)) / n.y);
      }
      return h;
    };
    slope = 0.0;
    for (std::size_t t = 0; t < 3; ++t) {
      const glm::dvec3 &u = m.vertices[m.triangles[t].x], &v = m.vertices[m.triangles[t].y],
                       &w = m.vertices[m.triangles[t].z];
      const glm::dvec3 n = glm::cross(v - u, w - u);
      slope = std::max(slope, std::hypot(n.x, n.z) / std::abs(n.y));
    }
    expect_near_edge = 1;
  }

  std::vector<std::string> messages;
  const HeightField gpu = render_height_field_vulkan(m, kMin, kMax, kRes, floor, top, validated(), &messages);
  const HeightField cpu = rasterise_mesh(m, kMin, kMax, kRes, floor);
  REQUIRE(cpu.height.size() == gpu.height.size());

  // Against the analytic surface: one texel's worth of its steepest slope, as for the plane.
  // Against the CPU rasteriser, where both cover a texel: the float bound, 1e-4 (top - floor).
  const double texel_worth = slope * std::max(gpu.texel().x, gpu.texel().y);
  const float floor_f = static_cast<float>(floor);
  std::size_t near_edge = 0, covered = 0, outside = 0;
  double worst_analytic = 0.0, worst_cpu = 0.0;
  for (std::uint32_t k = 0; k < gpu.nz; ++k)
    for (std::uint32_t i = 0; i < gpu.nx; ++i) {
      const std::size_t t = i + gpu.nx * k;
      const glm::dvec2 p = centre(gpu, i, k);
      const float g = gpu.height[t], c = cpu.height[t];
      const double h = analytic(p);
      // A centre on an edge may fall to either side (the GPU's top-left rule, the CPU's
      // tolerance): its coverage is not compared, but a covered one has the surface's height.
      if (edge_distance(m, p) < 1e-6) {
        ++near_edge;
        if (g != floor_f) REQUIRE(std::abs(g - h) <= texel_worth);
        continue;
      }
      REQUIRE((g > floor_f) == (c > floor_f));
      if (std::isnan(h)) {
        ++outside;
        REQUIRE(g == floor_f);  // no triangle: exactly `floor`
        continue;
      }
      ++covered;
      worst_analytic = std::max(worst_analytic, std::abs(g - h));
      worst_cpu = std::max(worst_cpu, static_cast<double>(std::abs(g - c)));
      REQUIRE(std::abs(g - h) <= texel_worth);
      REQUIRE(std::abs(g - c) <= 1e-4 * (top - floor));
    }
  INFO("covered " << covered << ", outside " << outside << ", near an edge " << near_edge
                  << "; largest error vs analytic " << worst_analytic << ", vs CPU " << worst_cpu);
  CHECK(covered > 500);
  CHECK(outside > 1000);
  CHECK(near_edge >= expect_near_edge);
  // The meshes are exactly their analytic surfaces: only float rounding is left.
  CHECK(worst_analytic <= 1e-4 * (top - floor));
  require_no_messages(messages);
}

TEST_CASE("texels with no triangle over them read floor", "[vulkan][height_render]") {
  std::vector<std::string> messages;
  SECTION("an empty mesh") {
    const HeightField f = render_height_field_vulkan({}, kMin, kMax, kRes, -0.25, 1.0, validated(), &messages);
    for (float h : f.height) REQUIRE(h == -0.25f);
  }
  SECTION("a small triangle in a corner") {
    // Covers texel centres near (1.5..1.9, 1.0..1.4) only.
    TriangleMesh m;
    m.vertices = {{1.5, 0.5, 1.0}, {1.9375, 0.5, 1.0}, {1.5, 0.5, 1.4375}};
    m.triangles = {{0, 1, 2}};
    const HeightField f = render_height_field_vulkan(m, kMin, kMax, kRes, -0.25, 1.0, validated(), &messages);
    std::size_t hits = 0;
    for (std::uint32_t k = 0; k < f.nz; ++k)
      for (std::uint32_t i = 0; i < f.nx; ++i) {
        const glm::dvec2 p = centre(f, i, k);
        const bool in = p.x > 1.5 && p.y > 1.0 && (p.x - 1.5) + (p.y - 1.0) < 0.4375;
        const float h = f.height[i + f.nx * k];
        if (in) {
          ++hits;
          REQUIRE(std::abs(h - 0.5f) < 1e-5f);
        } else {
          REQUIRE(h == -0.25f);
        }
      }
    CHECK(hits > 10);
  }
  require_no_messages(messages);
}

TEST_CASE("heights beyond [floor, top] are clamped to it", "[vulkan][height_render]") {
  // H = 2 x rises from -2 to 4 over the box; floor -0.5 and top 1.5 cut it on both sides.
  TriangleMesh m;
  m.vertices = {{-1.0, -2.0, -0.5}, {2.0, 4.0, -0.5}, {2.0, 4.0, 1.5}, {-1.0, -2.0, 1.5}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  const double floor = -0.5, top = 1.5;
  std::vector<std::string> messages;
  HeightField f;
  try {
    f = render_height_field_vulkan(m, kMin, kMax, kRes, floor, top, validated(), &messages);
  } catch (const std::invalid_argument& e) {
    // A device without depthClamp refuses vertices above top rather than clip them away.
    REQUIRE_THAT(std::string(e.what()), Catch::Contains("depthClamp"));
    require_no_messages(messages);
    return;
  }
  for (std::uint32_t k = 0; k < f.nz; ++k)
    for (std::uint32_t i = 0; i < f.nx; ++i) {
      const double h = std::clamp(2.0 * centre(f, i, k).x, floor, top);
      REQUIRE(std::abs(f.height[i + f.nx * k] - h) <= 1e-4 * (top - floor));
    }
  require_no_messages(messages);
}

TEST_CASE("the height-map render reports bad input and device limits clearly", "[vulkan][height_render]") {
  std::vector<std::string> messages;
  const TriangleMesh m = pyramid();
  // Far above any device's maxImageDimension2D (16384 on lavapipe): refused before allocation.
  CHECK_THROWS_AS(render_height_field_vulkan(m, kMin, kMax, {1u << 24, 4}, -0.5, 1.5, validated(), &messages),
                  DeviceCapacityError);
  CHECK_THROWS_AS(render_height_field_vulkan(m, kMax, kMin, kRes, -0.5, 1.5, validated(), &messages),
                  std::invalid_argument);
  CHECK_THROWS_AS(render_height_field_vulkan(m, kMin, kMax, {0, 4}, -0.5, 1.5, validated(), &messages),
                  std::invalid_argument);
  CHECK_THROWS_AS(render_height_field_vulkan(m, kMin, kMax, kRes, 1.5, -0.5, validated(), &messages),
                  std::invalid_argument);
  TriangleMesh nan = m;
  nan.vertices[4].y = NAN;
  CHECK_THROWS_AS(render_height_field_vulkan(nan, kMin, kMax, kRes, -0.5, 1.5, validated(), &messages),
                  std::invalid_argument);
  TriangleMesh bad = m;
  bad.triangles.push_back({0, 1, 5});
  CHECK_THROWS_AS(render_height_field_vulkan(bad, kMin, kMax, kRes, -0.5, 1.5, validated(), &messages),
                  std::invalid_argument);
  require_no_messages(messages);
}

TEST_CASE("a height-map render beside a live Vulkan backend leaves the backend working", "[vulkan][height_render]") {
  // Both load Vulkan through volk; the render must not take over the backend's device calls.
  const Scene scene = test::unit_box_scene();
  const auto particles = seed_particles(scene);
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(particles.size()));
  auto vk = test::validated_vulkan(plan);
  vk->set_state(initial_state(particles));
  vk->step();
  std::vector<std::string> messages;
  const HeightField f = render_height_field_vulkan(pyramid(), kMin, kMax, kRes, -0.5, 1.5, validated(), &messages);
  REQUIRE(f.height.size() == std::size_t{kRes.x} * kRes.y);
  vk->step();
  REQUIRE(vk->get_state().particles.size() == particles.size());
  require_no_messages(messages);
  test::require_no_validation_messages(*vk);
}

#ifndef _WIN32
TEST_CASE("the height-map render without a Vulkan driver says what to do", "[vulkan][height_render]") {
  // The loader scans for drivers at each vkCreateInstance; none are found here.
  const char* icd = std::getenv("VK_ICD_FILENAMES");
  const char* drivers = std::getenv("VK_DRIVER_FILES");
  const std::string saved_icd = icd ? icd : "", saved_drivers = drivers ? drivers : "";
  setenv("VK_ICD_FILENAMES", "/nonexistent/icd.json", 1);
  setenv("VK_DRIVER_FILES", "/nonexistent/icd.json", 1);
  bool threw = false;
  try {
    render_height_field_vulkan(pyramid(), kMin, kMax, kRes, -0.5, 1.5);
  } catch (const NoVulkanDeviceError& e) {
    threw = true;
    CHECK_THAT(std::string(e.what()), Catch::Contains("\"render\": \"cpu\"") && Catch::Contains("mesa-vulkan-drivers"));
  }
  if (icd) setenv("VK_ICD_FILENAMES", saved_icd.c_str(), 1);
  else unsetenv("VK_ICD_FILENAMES");
  if (drivers) setenv("VK_DRIVER_FILES", saved_drivers.c_str(), 1);
  else unsetenv("VK_DRIVER_FILES");
  REQUIRE(threw);
}
#endif
