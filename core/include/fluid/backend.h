// backend.h - what every backend (cpu, vulkan, ...) offers: lower a Plan, run it, read it back.
#pragma once

#include "fluid/plan.h"
#include "fluid/state.h"
#include "fluid/surface.h"

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace fluid {

// Every error of a GPU backend's device (VulkanError, D3D11Error and theirs derive from it), so
// that an app catches one type and includes no backend header. unavailable(): no usable device
// (no loader, driver or adapter, a feature missing) or a scene too large for the device there is
// (NoVulkanDeviceError, DeviceCapacityError, NoD3D11DeviceError), for which fluidsim and fluidview
// exit with 3; otherwise a call that failed or a shader that disagrees with its pass.
class DeviceError : public std::runtime_error {
 public:
  enum class Kind { Failure, Unavailable };
  explicit DeviceError(const std::string& what, Kind kind = Kind::Failure) : std::runtime_error(what), kind_(kind) {}
  Kind kind() const { return kind_; }
  bool unavailable() const { return kind_ == Kind::Unavailable; }

 private:
  Kind kind_;
};

// A scene too large for the host's memory on the CPU reference (fluid::Simulation refuses it
// before allocating): unavailable(), as a scene too large for a device is.
class HostMemoryError : public DeviceError {
 public:
  explicit HostMemoryError(const std::string& what) : DeviceError(what, Kind::Unavailable) {}
};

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
  // The solver's state a checkpoint holds beside the snapshot: DFSPH's warm starts of the live
  // particles by id, two each (empty without DFSPH).
  virtual std::vector<double> warm_starts() = 0;

  // Append particles to the live ones (an emitter's output), in slots [n_active, n_active + k).
  // Throws std::length_error beyond the plan's capacity.
  virtual void emit(const std::vector<Particle>& fresh) = 0;

  // Run passes [begin, end) of the plan once, in order.
  virtual void run_passes(std::size_t begin, std::size_t end) = 0;
  // One full time step; returns its scalars (the dt it used, the maxima of |v| and |a|; a
  // non-finite speed or acceleration anywhere shows as an infinite maximum).
  virtual StepScalars step() = 0;
  // The adaptive step's upper bound from the next step on, seconds, in (0, kDtMax] (policy.h):
  // kDtMax unless set (Simulation::advance shortens its last steps with it to end on a time); a
  // fixed time.dt is not affected. Throws std::invalid_argument outside that range.
  virtual void set_dt_cap(double seconds) = 0;

  // The liquid's surface of the live particles as they are now (docs/method.md §3): the iso-kSurfaceIso
  // surface of the volume-fraction field on make_surface_grid(scene, surface.cell_ratio). The GPU
  // backends run the plan's surface passes; the CPU backend is their double-precision reference.
  virtual SurfaceMesh extract_surface() = 0;

  // The same surface by the paper's own route (docs/method.md §3): marching cubes in a geometry
  // shader whose triangles stream output (Direct3D 11) or transform feedback (Vulkan) captures;
  // triangle i (vertices 3i..3i+2, not welded) is triangle i of extract_surface(). An optional
  // capability: has_geometry_shader_route() says whether this backend on its device has it;
  // without it surface_geometry_shader() throws std::logic_error naming the backend.
  virtual bool has_geometry_shader_route() const { return false; }
  virtual SurfaceMesh surface_geometry_shader() {
    throw std::logic_error("backend '" + name() + "' has no geometry-shader route to the surface");
  }

  // The liquid where it lies on a GPU backend's device, for drawing it there without reading it
  // back (an optional capability: has_device_buffers(); without it the two calls below throw
  // std::logic_error naming the backend). Handles are the device API's: Vulkan, VkBuffer;
  // Direct3D 11, the buffer's ID3D11ShaderResourceView* (d3d11_backend.h: structured buffers
  // cannot be vertex or index buffers there, so a draw reads them by SV_VertexID).
  // surface_on_device() runs the surface passes, as extract_surface() does, and leaves the mesh
  // in the vertex buffer (SurfaceVertex, interop.h: 32 bytes, world position and unit normal as
  // float4s) and the index buffer (uint32, a triangle list); particles_on_device() names the
  // particle buffer (gpu::Particle, 32 bytes: position at 0, velocity at 16; the first
  // `particles` are live). Both stay valid, with that content, until the next call that runs
  // passes on the backend (step, run_passes, a surface, set_state, emit). On Vulkan the work that
  // wrote them is complete when the call returns; a draw reading them needs a memory barrier
  // from compute-shader writes to vertex-attribute and index reads, and must be complete before
  // the backend runs passes again (the renderer, fluid/scene_draw.h, does both).
  //
  // draw_args (with surface_on_device) is the buffer that holds the mesh's indexed-draw
  // arguments at byte draw_args_offset, written on the device by the surface passes
  // (gpu::SurfaceCounts::draw_indexed: indexCount, instanceCount, firstIndex, vertexOffset,
  // firstInstance), for an indirect draw that needs no count on the host: Vulkan, the VkBuffer
  // for vkCmdDrawIndexedIndirect (a draw-indirect read after the same barrier); Direct3D 11, an
  // ID3D11Buffer* made with D3D11_RESOURCE_MISC_DRAWINDIRECT_ARGS for DrawInstancedIndirect
  // (its first four words) with the indices read by SV_VertexID.
  struct DeviceBuffers {
    std::uint64_t vertices = 0, indices = 0, particles = 0;  // buffer handles, 0: none
    std::uint32_t vertex_count = 0, index_count = 0, particle_count = 0;
    std::uint64_t draw_args = 0, draw_args_offset = 0;
  };
  virtual bool has_device_buffers() const { return false; }
  virtual DeviceBuffers surface_on_device() {
    throw std::logic_error("backend '" + name() + "' keeps no surface on a device to draw from");
  }
  virtual DeviceBuffers particles_on_device() {
    throw std::logic_error("backend '" + name() + "' keeps no particles on a device to draw from");
  }

  // The raw bytes of one of the plan's resources as the device holds them, for tests of single
  // passes (a texture: its texels, rows tightly packed, as uploaded; a sampler: none). An
  // optional capability of the GPU backends (has_raw_buffers()); elsewhere it throws
  // std::logic_error naming the backend.
  virtual bool has_raw_buffers() const { return false; }
  virtual std::vector<std::byte> read_buffer(ResourceId id) {
    (void)id;
    throw std::logic_error("backend '" + name() + "' has no device buffers to read");
  }

  // Per-pass timings accumulated since construction or the last reset_timings().
  virtual std::vector<PassTiming> pass_timings() const = 0;
  virtual void reset_timings() = 0;
};

// A state holding only the particles, as a backend's set_state() takes it at the start of a run.
State initial_state(std::vector<Particle> particles);

}  // namespace fluid
