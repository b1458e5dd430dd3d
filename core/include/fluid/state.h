// state.h - the host-side copy of every buffer of the SPH step, in double precision.
//
// The CPU reference computes on it directly; GPU backends convert to and from it when a state is
// uploaded or read back. Tests use it to hand one backend's state to another and compare.
#pragma once

#include "fluid/resources.h"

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
  // DFSPH (zero with WCSPH): each solve's iterations this step and its last error estimate
  // (fractions of rho_0: the mean density change over the step, the mean density error).
  std::uint32_t iterations_divergence = 0, iterations_density = 0;
  double error_divergence = 0.0, error_density = 0.0;
  std::uint32_t dt_bound = 0;  // FLUID_DT_* (interop.h): the bound that set dt
};
// The name of a FLUID_DT_* bound: "fixed", "cfl", "force", "viscous", "tension", "max".
const char* dt_bound_name(std::uint32_t bound);

// The host array of a HostArray kind (resources.def's host): what the State holds for it.
template <class T>
using HostVector = std::vector<T>;
#define FLUID_STATE_ARRAY_None(name)
#define FLUID_STATE_ARRAY_Particles(name) HostVector<Particle> name;
#define FLUID_STATE_ARRAY_U32(name) HostVector<std::uint32_t> name;
#define FLUID_STATE_ARRAY_F64(name) HostVector<double> name;
#define FLUID_STATE_ARRAY_Vec3(name) HostVector<glm::dvec3> name;

// One array for each resource of the table (fluid/resources.def) with a host array, under the
// resource's name, each element one of the resource's (the neighbour record: its uints): e.g.
// `particles` (in the cell order of the last step; may be shorter than the capacity: set_state
// pads it with unused slots), `sorted`, `density` (of sorted[i]), `boundary_pressure` (of each
// boundary sample). An array may be left empty: the backend then fills it with zeros.
struct State {
#define FLUID_RESOURCE(id, name, slot, kind, format, element, count, part, host, checkpoint) \
  FLUID_STATE_ARRAY_##host(name)
#include "fluid/resources.def"
  StepScalars step;
};

// The bytes of a host array's element on the device (gpu::Particle, uint, float, float4).
inline constexpr std::size_t device_element_size(const HostVector<Particle>&) { return 32; }
inline constexpr std::size_t device_element_size(const HostVector<std::uint32_t>&) { return 4; }
inline constexpr std::size_t device_element_size(const HostVector<double>&) { return 4; }
inline constexpr std::size_t device_element_size(const HostVector<glm::dvec3>&) { return 16; }

// Calls f(ResourceId, states.array...) for each of the State's arrays, in the table's order, with
// that array of every state given (State or const State): one state to read or fill its arrays,
// two to compare them.
template <class F, class... S>
void for_each_array(F&& f, S&... states) {
#define FLUID_VISIT_None(id, name)
#define FLUID_VISIT_Particles(id, name) f(ResourceId::id, states.name...);
#define FLUID_VISIT_U32(id, name) f(ResourceId::id, states.name...);
#define FLUID_VISIT_F64(id, name) f(ResourceId::id, states.name...);
#define FLUID_VISIT_Vec3(id, name) f(ResourceId::id, states.name...);
#define FLUID_RESOURCE(id, name, slot, kind, format, element, count, part, host, checkpoint) \
  FLUID_VISIT_##host(id, name)
#include "fluid/resources.def"
#undef FLUID_VISIT_None
#undef FLUID_VISIT_Particles
#undef FLUID_VISIT_U32
#undef FLUID_VISIT_F64
#undef FLUID_VISIT_Vec3
}

}  // namespace fluid
