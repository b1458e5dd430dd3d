#include "fluid/emitters.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace fluid {

namespace {
const double kGoldenAngle = std::numbers::pi * (3.0 - std::sqrt(5.0));  // 137.5 degrees
}  // namespace

std::uint32_t disc_points(const Emitter& e, double spacing) {
  return static_cast<std::uint32_t>(
      std::max(1.0, std::round(std::numbers::pi * e.radius * e.radius / (spacing * spacing))));
}

double rest_density_rate(const Emitter& e, double spacing) { return e.speed * disc_points(e, spacing) / spacing; }

EmitterSchedule::EmitterSchedule(const Scene& scene, std::uint32_t first_id) : first_id_(first_id), next_id_(first_id) {
  const double s = scene.fluid.spacing;
  for (const Emitter& e : scene.emitters) {
    Stream st;
    st.e = e;
    st.e.direction = glm::normalize(e.direction);
    const glm::dvec3 d = st.e.direction;
    // Two axes across the stream: any vector not parallel to d, made orthogonal.
    const glm::dvec3 other = std::abs(d.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
    const glm::dvec3 u = glm::normalize(glm::cross(d, other)), w = glm::cross(d, u);
    // Vogel's sunflower spiral: N points at r_k = R sqrt((k + 1/2) / N), theta_k = k x the golden
    // angle, one per s^2 of the disc's area, so the stream is round, without a lattice's rows.
    const auto n = static_cast<int>(disc_points(e, s));
    st.u = u, st.w = w;
    for (int i = 0; i < n; ++i) {
      const double r = e.radius * std::sqrt((i + 0.5) / n), theta = i * kGoldenAngle;
      st.disc.push_back({r * std::cos(theta), r * std::sin(theta)});
    }
    st.total =
        static_cast<std::uint64_t>(std::ceil(e.rate * std::max(0.0, std::min(e.stop, scene.time.duration) - e.start)));
    streams_.push_back(std::move(st));
  }
}

std::vector<Particle> EmitterSchedule::due(double t) {
  std::vector<Particle> out;
  for (Stream& st : streams_) {
    if (t < st.e.start) continue;
    // (compared as doubles first: a time far past the stream's end would not fit the integer)
    const double by_now = std::floor((t - st.e.start) * st.e.rate) + 1.0;
    const std::uint64_t until = by_now < static_cast<double>(st.total) ? static_cast<std::uint64_t>(by_now) : st.total;
    for (; st.released < until; ++st.released) {
      const double t_k = st.e.start + static_cast<double>(st.released) / st.e.rate;
      Particle p;
      // Each pass over the disc turned by the golden angle, so that the layers do not line up.
      const glm::dvec2 q = st.disc[st.released % st.disc.size()];
      const double turn = static_cast<double>(st.released / st.disc.size()) * kGoldenAngle;
      const double a = q.x * std::cos(turn) - q.y * std::sin(turn), b = q.x * std::sin(turn) + q.y * std::cos(turn);
      p.position = st.e.position + a * st.u + b * st.w + st.e.direction * (st.e.speed * (t - t_k));
      p.velocity = st.e.direction * st.e.speed;
      p.id = next_id_++;
      out.push_back(p);
    }
  }
  return out;
}

std::uint64_t EmitterSchedule::total() const {
  std::uint64_t n = 0;
  for (const auto& st : streams_) n += st.total;
  return n;
}

std::uint64_t EmitterSchedule::released() const {
  std::uint64_t n = 0;
  for (const auto& st : streams_) n += st.released;
  return n;
}

std::vector<std::uint64_t> EmitterSchedule::progress() const {
  std::vector<std::uint64_t> out;
  for (const auto& st : streams_) out.push_back(st.released);
  return out;
}

void EmitterSchedule::restore(const std::vector<std::uint64_t>& released, std::uint64_t live) {
  if (released.size() != streams_.size())
    throw std::invalid_argument("emitters: progress of " + std::to_string(released.size()) +
                                " emitters for a scene with " + std::to_string(streams_.size()));
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < released.size(); ++i) {
    if (released[i] > streams_[i].total)
      throw std::invalid_argument("emitters: emitter " + std::to_string(i) + " released " +
                                  std::to_string(released[i]) + " particles of its " +
                                  std::to_string(streams_[i].total));
    sum += released[i];
  }
  if (live != first_id_ + sum)
    throw std::invalid_argument("emitters: " + std::to_string(live) + " particles, not the " +
                                std::to_string(first_id_) + " seeded and the " + std::to_string(sum) + " released");
  for (std::size_t i = 0; i < released.size(); ++i) streams_[i].released = released[i];
  next_id_ = static_cast<std::uint32_t>(first_id_ + sum);
}

}  // namespace fluid
