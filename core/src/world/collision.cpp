// collision.cpp - the height-map collision of docs/method.md §2 in double (see collision.h).
#include "fluid/collision.h"

#include "fluid/interop.h"
#include "fluid/kernels.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace fluid {

double terrain_clearance(const HeightField& f, const glm::dvec3& x, double contact) {
  return x.y - sample_height(f, x.x, x.z) - contact;
}

namespace {

void bisect(const HeightField& f, glm::dvec3& lo, glm::dvec3& hi, double tolerance, double contact) {
  for (std::uint32_t k = 0; k < FLUID_TERRAIN_MAX_BISECTIONS && glm::length(hi - lo) > tolerance; ++k) {
    const glm::dvec3 m = 0.5 * (lo + hi);
    (terrain_clearance(f, m, contact) < 0.0 ? hi : lo) = m;
  }
}

}  // namespace

glm::dvec3 find_crossing(const HeightField& f, const glm::dvec3& a, const glm::dvec3& b, double step, double tolerance,
                         double contact) {
  const double horizontal = glm::length(glm::dvec2(b.x - a.x, b.z - a.z));
  // A non-finite move (a particle blown up, which the step's check then reports) takes one step:
  // the clamp passes a NaN through, and its cast to an integer would be undefined.
  const double n = std::ceil(horizontal / step);
  const auto steps = std::isfinite(n)
                         ? static_cast<std::uint32_t>(std::clamp(n, 1.0, static_cast<double>(FLUID_TERRAIN_MAX_STEPS)))
                         : 1u;
  glm::dvec3 lo = a, hi = b;
  for (std::uint32_t k = 1; k <= steps; ++k) {
    const glm::dvec3 q = a + (b - a) * (static_cast<double>(k) / steps);
    if (terrain_clearance(f, q, contact) < 0.0) {
      hi = q;
      break;
    }
    lo = q;
  }
  bisect(f, lo, hi, tolerance, contact);
  return lo;
}

glm::dvec3 bisect_crossing(const HeightField& f, const glm::dvec3& a, const glm::dvec3& b, double tolerance,
                           double contact) {
  glm::dvec3 lo = a, hi = b;
  bisect(f, lo, hi, tolerance, contact);
  return lo;
}

bool collide_with_terrain(const HeightField& f, const TerrainCollision& k, const glm::dvec3& a, Particle& p) {
  const glm::dvec3 b = p.position;
  const double contact = 0.5 * k.eps;
  if (terrain_clearance(f, b, contact) >= 0.0) return false;
  glm::dvec3 d = b, normal;
  if (terrain_clearance(f, a, contact) < 0.0) {
    normal = sample_normal(f, b.x, b.z);  // already below at the start: straight up
  } else {
    const glm::dvec3 c = find_crossing(f, a, b, k.step, k.tolerance, contact);
    normal = sample_normal(f, c.x, c.z);
    d = b + k.c * glm::dot(c - b, normal) * normal;
  }
  const double vn = glm::dot(p.velocity, normal);
  if (vn < 0.0) p.velocity -= k.c * vn * normal;
  d.x = std::clamp(d.x, k.domain.min.x, k.domain.max.x);
  d.z = std::clamp(d.z, k.domain.min.z, k.domain.max.z);
  const double ground = sample_height(f, d.x, d.z);
  if (d.y < ground + k.eps) d.y = ground + k.eps;
  p.position = d;
  return true;
}

}  // namespace fluid
