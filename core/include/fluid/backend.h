// backend.h - what every backend (cpu, vulkan, ...) offers: lower a Plan, run it, read it back.
#pragma once

#include "fluid/plan.h"
#include "fluid/state.h"
#include "fluid/surface.h"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace fluid {

struct PassTiming {
  std::string name;
  double total_ms = 0.0;  // summed over all runs of the pass (GPU timestamps on GPU backends)
  std::uint64_t runs = 0;
  double mean_ms() const { return runs ? total_ms / static_cast<double>(runs) : 0.0; }
};

// What the outputs need after a step: the particle state and its density and pressure
// (index i of each refers to the same particle: the density pass ran on sorted[i], and the
// integration wrote sorted[i] to particles[i]).
struct Snapshot {
  std::vector<Particle> particles;
  std::vector<double> density;
  std::vector<double> pressure;
  StepScalars step;
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string name() const = 0;
  virtual std::string device_name() const = 0;
  virtual const Plan& plan() const = 0;

  // Replace every buffer by the given state. Arrays left empty are zero-filled; arrays that are
  // present must have the plan's sizes.
  virtual void set_state(const State& state) = 0;
  // Read every buffer back.
  virtual State get_state() = 0;
  // Read back only what the outputs need.
  virtual Snapshot snapshot() = 0;

  // Append particles to the live ones (an emitter's output), in slots [n_active, n_active + k).
  // Throws std::length_error beyond the plan's capacity.
  virtual void emit(const std::vector<Particle>& fresh) = 0;

  // Run passes [begin, end) of the plan once, in order.
  virtual void run_passes(std::size_t begin, std::size_t end) = 0;
  // One full time step; returns its scalars (the dt it used, the maxima of |v| and |a|; a
  // non-finite speed or acceleration anywhere shows as an infinite maximum).
  virtual StepScalars step() = 0;

  // The liquid's surface of the live particles as they are now (METHOD.md §3): the iso-kSurfaceIso
  // surface of the volume-fraction field on make_surface_grid(scene, surface.cell_ratio). The GPU
  // backends run the plan's surface passes; the CPU backend is their double-precision reference.
  virtual SurfaceMesh extract_surface() = 0;

  // The same surface by the paper's own route (METHOD.md §3): marching cubes in a geometry
  // shader whose triangles stream output (Direct3D 11) or transform feedback (Vulkan) captures;
  // triangle i (vertices 3i..3i+2, not welded) is triangle i of extract_surface(). An optional
  // capability: has_geometry_shader_route() says whether this backend on its device has it;
  // without it surface_geometry_shader() throws std::logic_error naming the backend.
  virtual bool has_geometry_shader_route() const { return false; }
  virtual SurfaceMesh surface_geometry_shader() {
    throw std::logic_error("backend '" + name() + "' has no geometry-shader route to the surface");
  }

  // Per-pass timings accumulated since construction or the last reset_timings().
  virtual std::vector<PassTiming> pass_timings() const = 0;
  virtual void reset_timings() = 0;
};

// A state holding only the particles, as a backend's set_state() takes it at the start of a run.
State initial_state(std::vector<Particle> particles);

}  // namespace fluid
