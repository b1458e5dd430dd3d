// camera.cpp - the picture's camera: default framing, view and projection (Vulkan conventions).
#include "fluid/camera.h"

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace fluid {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Where the default camera stands, seen from the domain's centre: in front (+z), to the right
// (+x) and above (+y), so that the box's length, height and depth all show.
const glm::dvec3 kDefaultDirection{0.55, 0.5, 1.0};
constexpr double kFrameMargin = 0.9;  // the corners stay within this fraction of the half-image

std::array<glm::dvec3, 8> corners(const Box& b) {
  std::array<glm::dvec3, 8> c;
  for (int i = 0; i < 8; ++i)
    c[static_cast<std::size_t>(i)] = {(i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y,
                                      (i & 4) ? b.max.z : b.min.z};
  return c;
}

double half_diagonal(const Box& b) { return 0.5 * glm::length(b.max - b.min); }

}  // namespace

glm::dmat4 view_matrix(const Camera& camera) {
  const glm::dvec3 forward = glm::normalize(camera.target - camera.position);
  const glm::dvec3 up = std::abs(forward.y) > 0.999 ? glm::dvec3(0.0, 0.0, -forward.y) : glm::dvec3(0.0, 1.0, 0.0);
  return glm::lookAtRH(camera.position, camera.target, up);
}

glm::dmat4 projection_matrix(const Camera& camera, double aspect, double near, double far) {
  const double f = 1.0 / std::tan(0.5 * camera.fov_deg * kPi / 180.0);
  glm::dmat4 p(0.0);  // p[column][row]
  p[0][0] = f / aspect;
  p[1][1] = -f;  // Vulkan's framebuffer y grows downwards
  p[2][2] = far / (near - far);
  p[2][3] = -1.0;
  p[3][2] = near * far / (near - far);
  return p;
}

ClipRange clip_range(const Camera& camera, const Box& domain) {
  // The surface mesh reaches h beyond the walls and splashes fly up to them: a margin of a
  // quarter of the radius keeps them in.
  const double r = 1.25 * half_diagonal(domain);
  const double d = glm::length(camera.position - 0.5 * (domain.min + domain.max));
  ClipRange c;
  c.far = d + r;
  c.near = std::max(d - r, 1e-3 * c.far);
  return c;
}

Projected project(const Camera& camera, const Box& domain, double width, double height, const glm::dvec3& p) {
  const ClipRange range = clip_range(camera, domain);
  const glm::dvec4 clip =
      projection_matrix(camera, width / height, range.near, range.far) * view_matrix(camera) * glm::dvec4(p, 1.0);
  Projected out;
  out.w = clip.w;
  if (clip.w <= 0.0) return out;
  out.x = (clip.x / clip.w + 1.0) * 0.5 * width;
  out.y = (clip.y / clip.w + 1.0) * 0.5 * height;
  out.depth = clip.z / clip.w;
  return out;
}

Camera default_camera(const Box& domain, double fov_deg, double aspect) {
  if (!(domain.max.x > domain.min.x && domain.max.y > domain.min.y && domain.max.z > domain.min.z))
    throw std::invalid_argument("default_camera: the domain box is empty");
  if (!(fov_deg > 0.0 && fov_deg < 180.0))
    throw std::invalid_argument("default_camera: fov must lie in (0, 180) degrees");
  if (!(aspect > 0.0) || !std::isfinite(aspect)) throw std::invalid_argument("default_camera: aspect must be > 0");
  Camera cam;
  cam.fov_deg = fov_deg;
  cam.target = 0.5 * (domain.min + domain.max);
  const glm::dvec3 dir = glm::normalize(kDefaultDirection);
  const double half_fov_y = 0.5 * fov_deg * kPi / 180.0;
  const double half_fov_x = std::atan(std::tan(half_fov_y) * aspect);
  const double r = half_diagonal(domain);
  // The corners' extent in normalised image coordinates ([-1, 1] across the image).
  struct Extent {
    bool in_front = true;
    glm::dvec2 lo{HUGE_VAL}, hi{-HUGE_VAL};
  };
  const auto extent = [&](const glm::dvec3& target, double dist) {
    Camera c = cam;
    c.target = target;
    c.position = target + dist * dir;
    Extent e;
    for (const glm::dvec3& p : corners(domain)) {
      const Projected q = project(c, domain, 2.0 * aspect, 2.0, p);
      const glm::dvec2 n(q.x / aspect - 1.0, q.y - 1.0);
      e.in_front = e.in_front && q.w > 0.0;
      e.lo = glm::min(e.lo, n);
      e.hi = glm::max(e.hi, n);
    }
    return e;
  };
  const auto fits = [&](const glm::dvec3& target, double dist) {
    const Extent e = extent(target, dist);
    return e.in_front && std::max(-e.lo.x, e.hi.x) <= kFrameMargin && std::max(-e.lo.y, e.hi.y) <= kFrameMargin;
  };
  // Far enough for the bounding sphere to fit the narrower field of view (within the margin);
  // then, a few times over: centre the corners' extent in the image by moving the target across
  // the view, and come closer while every corner stays within the margin (the sphere is loose
  // for a long box, and a box seen from above projects off-centre).
  double d = r / (kFrameMargin * std::sin(std::min(half_fov_x, half_fov_y)));
  glm::dvec3 target = cam.target;
  for (int round = 0; round < 40; ++round) {
    while (!fits(target, d)) d /= 0.98;
    while (d > r && fits(target, 0.98 * d)) d *= 0.98;
    const Extent e = extent(target, d);
    const glm::dvec2 off = 0.5 * (e.lo + e.hi);  // x right, y down
    Camera c = cam;
    c.target = target;
    c.position = target + d * dir;
    const glm::dmat4 view = view_matrix(c);
    const glm::dvec3 right(view[0][0], view[1][0], view[2][0]), up(view[0][1], view[1][1], view[2][1]);
    // Half the shift a point at the target's depth needs: nearer corners move more (perspective).
    target += 0.5 * d * (off.x * std::tan(half_fov_x) * right - off.y * std::tan(half_fov_y) * up);
  }
  while (!fits(target, d)) d /= 0.98;
  cam.target = target;
  cam.position = target + d * dir;
  return cam;
}

Camera scene_camera(const Scene& scene) {
  const RenderParams& r = scene.render;
  if (r.camera_position && r.camera_target) return {*r.camera_position, *r.camera_target, r.fov_deg};
  return default_camera(scene.domain, r.fov_deg, static_cast<double>(r.width) / static_cast<double>(r.height));
}

glm::dvec3 camera_light(const Camera& camera) {
  glm::dvec3 back = camera.position - camera.target;
  back.y = 0.0;
  back = glm::length(back) > 0.0 ? glm::normalize(back) : glm::dvec3(0.0, 0.0, 1.0);
  const glm::dvec3 right = glm::cross(-back, glm::dvec3(0.0, 1.0, 0.0));
  return glm::normalize(glm::dvec3(0.0, 1.0, 0.0) + 0.35 * right + 0.55 * back);
}

}  // namespace fluid
