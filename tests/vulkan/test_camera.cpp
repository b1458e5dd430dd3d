// test_camera.cpp - the picture's camera (default framing, projection): no device needed.
#include "fluid/camera.h"

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>

using namespace fluid;

TEST_CASE("the default camera frames the whole domain", "[camera]") {
  // Long, tall, flat and cubic boxes, away from the origin too, at several fields of view and
  // image shapes: every corner projects inside the image, in front of the camera, within the
  // clip range; and the framing is tight and centred.
  const std::array<Box, 5> boxes{{{{0, 0, 0}, {1.6, 1.0, 0.5}},
                                  {{0, 0, 0}, {1, 1, 1}},
                                  {{-3, 10, 2}, {-2.5, 14, 2.2}},
                                  {{100, -1, 50}, {140, 1, 90}},
                                  {{0, 0, 0}, {0.1, 0.02, 3}}}};
  for (const Box& box : boxes)
    for (double fov : {20.0, 45.0, 90.0})
      for (const auto [w, h] : {std::array<double, 2>{960, 540}, {540, 960}, {256, 256}}) {
        const Camera cam = default_camera(box, fov, w / h);
        double reach = 0.0;
        glm::dvec2 lo(HUGE_VAL), hi(-HUGE_VAL);
        for (int c = 0; c < 8; ++c) {
          const glm::dvec3 p((c & 1) ? box.max.x : box.min.x, (c & 2) ? box.max.y : box.min.y,
                             (c & 4) ? box.max.z : box.min.z);
          const Projected q = project(cam, box, w, h, p);
          INFO("box " << box.min.x << ".." << box.max.x << ", fov " << fov << ", " << w << "x" << h << ", corner "
                      << c);
          REQUIRE(q.w > 0.0);
          REQUIRE(q.x >= 0.0);
          REQUIRE(q.x <= w);
          REQUIRE(q.y >= 0.0);
          REQUIRE(q.y <= h);
          REQUIRE(q.depth > 0.0);
          REQUIRE(q.depth < 1.0);
          reach = std::max({reach, std::abs(q.x / w - 0.5), std::abs(q.y / h - 0.5)});
          lo = glm::min(lo, glm::dvec2(q.x / w, q.y / h));
          hi = glm::max(hi, glm::dvec2(q.x / w, q.y / h));
        }
        // Tight (a corner reaches the outer 10% on some side) unless the camera stands at the
        // bounding sphere, as close as it comes; and centred.
        const double r = 0.5 * glm::length(box.max - box.min);
        CHECK((reach > 0.4 || glm::length(cam.position - cam.target) < 1.03 * r));
        CHECK(0.5 * (lo.x + hi.x) == Approx(0.5).margin(0.03));
        CHECK(0.5 * (lo.y + hi.y) == Approx(0.5).margin(0.03));
        // From the front-right and above.
        CHECK(cam.position.x > cam.target.x);
        CHECK(cam.position.y > cam.target.y);
        CHECK(cam.position.z > cam.target.z);
      }
  CHECK_THROWS_AS(default_camera({{0, 0, 0}, {1, 0, 1}}, 45, 1.0), std::invalid_argument);
  CHECK_THROWS_AS(default_camera(boxes[0], 180, 1.0), std::invalid_argument);
  CHECK_THROWS_AS(default_camera(boxes[0], 45, 0.0), std::invalid_argument);
}

TEST_CASE("the projection puts the target at the image's centre, up at the top", "[camera]") {
  const Box box{{0, 0, 0}, {1, 1, 1}};
  const Camera cam{{0.5, 0.5, 4.0}, {0.5, 0.5, 0.5}, 60.0};
  const Projected centre = project(cam, box, 200, 100, cam.target);
  CHECK(centre.x == Approx(100.0));
  CHECK(centre.y == Approx(50.0));
  const Projected above = project(cam, box, 200, 100, {0.5, 0.9, 0.5});
  const Projected right = project(cam, box, 200, 100, {0.9, 0.5, 0.5});
  CHECK(above.y < 50.0);  // image rows grow downwards
  CHECK(right.x > 100.0);
  // 30 degrees off the axis is the top edge of a 60-degree view.
  const Projected top = project(cam, box, 200, 100, {0.5, 0.5 + 3.5 * std::tan(3.14159265358979 / 6), 0.5});
  CHECK(top.y == Approx(0.0).margin(1e-9));
  // Behind the camera.
  CHECK(project(cam, box, 200, 100, {0.5, 0.5, 5.0}).w < 0.0);
  // Straight down: a valid view (up falls back to a horizontal axis).
  const Camera down{{0.5, 3.0, 0.5}, {0.5, 0.0, 0.5}, 45.0};
  const Projected q = project(down, box, 100, 100, {0.5, 0.0, 0.5});
  CHECK(q.x == Approx(50.0));
  CHECK(q.y == Approx(50.0));
}
