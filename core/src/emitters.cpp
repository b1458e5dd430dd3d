#include "fluid/emitters.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace fluid {

EmitterSchedule::EmitterSchedule(const Scene& scene, std::uint32_t first_id) : next_id_(first_id) {
  const double s = scene.fluid.spacing;
  for (const Emitter& e : scene.emitters) {
    Stream st;
    st.e = e;
    st.e.direction = glm::normalize(e.direction);
    const glm::dvec3 d = st.e.direction;
    // Two axes across the stream: any vector not parallel to d, made orthogonal.
    const glm::dvec3 other = std::abs(d.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
    const glm::dvec3 u = glm::normalize(glm::cross(d, other)), w = glm::cross(d, u);
    const int k = static_cast<int>(std::floor(e.radius / s));
    for (int i = -k; i <= k; ++i)
      for (int j = -k; j <= k; ++j)
        if (std::hypot(i * s, j * s) <= e.radius + 1e-12) st.disc.push_back(s * (double(i) * u + double(j) * w));
    st.total =
        static_cast<std::uint64_t>(std::ceil(e.rate * std::max(0.0, std::min(e.stop, scene.time.duration) - e.start)));
    streams_.push_back(std::move(st));
  }
}

std::vector<Particle> EmitterSchedule::due(double t) {
  std::vector<Particle> out;
  for (Stream& st : streams_) {
    if (t < st.e.start) continue;
    const auto by_now = static_cast<std::uint64_t>(std::floor((t - st.e.start) * st.e.rate)) + 1;
    const std::uint64_t until = std::min(st.total, by_now);
    for (; st.released < until; ++st.released) {
      const double t_k = st.e.start + static_cast<double>(st.released) / st.e.rate;
      Particle p;
      p.position = st.e.position + st.disc[st.released % st.disc.size()] + st.e.direction * (st.e.speed * (t - t_k));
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

}  // namespace fluid
