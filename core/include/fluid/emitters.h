// emitters.h - when and where emitters release particles: a deterministic schedule that every
// backend is fed from, so that all of them receive exactly the same particles.
#pragma once

#include "fluid/scene.h"
#include "fluid/state.h"

#include <glm/vec2.hpp>

#include <cstdint>
#include <vector>

namespace fluid {

// Each emitter releases particle k at t_k = start + k / rate (k < ceil(rate (min(stop, duration)
// - start)), the count Scene::capacity() reserves), at the k-th point (cyclically) of a sunflower
// spiral over its disc (one point per spacing^2 of its area; each pass over the disc turned by
// the golden angle, so the stream is round and its layers do not line up), moving at `speed`
// along `direction`. Released
// late (at the first step at or after t_k), a particle is placed where the stream has carried it
// by then. A stream at rest density needs rate ~ speed * pi radius^2 / spacing^3.
// The points of an emitter's disc, round(pi radius^2 / spacing^2) and at least one, and the rate
// that releases its stream at rest density: a layer of them every spacing along the stream,
// speed * points / spacing particles per second.
std::uint32_t disc_points(const Emitter& e, double spacing);
double rest_density_rate(const Emitter& e, double spacing);

class EmitterSchedule {
 public:
  EmitterSchedule(const Scene& scene, std::uint32_t first_id);
  // The particles due by time t that have not been released yet.
  std::vector<Particle> due(double t);
  std::uint64_t total() const;     // all the particles the emitters will release
  std::uint64_t released() const;  // so far
  // How far each emitter has got: the particles it has released, in the scene's emitter order
  // (the next one it releases is its k = released-th, due at start + k / rate). What a checkpoint
  // saves; restore() puts a fresh schedule of the same scene there (the next ids follow on from
  // first_id + the total released). Throws std::invalid_argument for another emitter count, a
  // count beyond an emitter's total, or `live` particles other than first_id + the total
  // released (the seeded ones and the emitted: a checkpoint's particles).
  std::vector<std::uint64_t> progress() const;
  void restore(const std::vector<std::uint64_t>& released, std::uint64_t live);

 private:
  struct Stream {
    Emitter e;
    std::vector<glm::dvec2> disc;  // the spiral's points over the disc, in (u, w)
    glm::dvec3 u{0.0}, w{0.0};     // the two axes across the stream
    std::uint64_t total = 0, released = 0;
  };
  std::vector<Stream> streams_;
  std::uint32_t first_id_;
  std::uint32_t next_id_;
};

}  // namespace fluid
