// state.h - the host-side copy of every buffer of the SPH step, in double precision.
//
// The CPU reference computes on it directly; GPU backends convert to and from it when a state is
// uploaded or read back. Tests use it to hand one backend's state to another and compare.
#pragma once

#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

namespace fluid {

struct Particle {
  glm::dvec3 position{0.0};
  std::uint32_t id = 0;
  glm::dvec3 velocity{0.0};
};

struct StepScalars {
  double max_speed = 0.0;      // max |v| seen by the forces pass
  double max_accel = 0.0;      // max |a| computed by the forces pass
  double dt = 0.0;             // dt chosen by the time-step pass
  std::uint32_t n_active = 0;  // live particles; the arrays hold the plan's capacity
};

struct State {
  std::vector<Particle> particles;          // the state, in the cell order of the last step (may be shorter
                                            // than the capacity: set_state pads it with unused slots)
  std::vector<Particle> sorted;             // particles reordered by cell
  std::vector<std::uint32_t> cell_of;       // cell of particles[i]
  std::vector<std::uint32_t> rank;          // rank of particles[i] within its cell
  std::vector<std::uint32_t> cell_count;    // particles per cell
  std::vector<std::uint32_t> cell_start;    // exclusive prefix sum of cell_count
  std::vector<std::uint32_t> block_sums;    // per-block totals of the prefix sum
  std::vector<double> density;              // of sorted[i]
  std::vector<double> pressure;             // of sorted[i]
  std::vector<glm::dvec3> accel;            // of sorted[i]
  std::vector<double> boundary_pressure;    // of each boundary sample (Plan::boundary)
  std::vector<glm::dvec3> particle_normal;  // of sorted[i], with surface tension or adhesion
  std::vector<std::uint32_t> neighbours;    // 4 FLUID_NEIGHBOUR_TEXELS per particle: sorted[i]'s within h (interop.h)
  std::vector<std::uint32_t> neighbour_count;  // of sorted[i] (FLUID_NEIGHBOURS_UNLISTED set: not all in the masks)
  StepScalars step;
};

}  // namespace fluid
