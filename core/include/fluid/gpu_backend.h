// gpu_backend.h - what every GPU backend does alike, written once: the plan's passes lowered in
// one list (the step's, then the surface's), the state's upload and readback, emission into the
// free particle slots, the step and its scalars, the surface with its grow-and-run-again when the
// mesh does not fit its buffers, and the per-pass timings. A GPU API (backend_vulkan/,
// backend_d3d11/) implements the narrow device interface below: buffers by ResourceId, a run of
// lowered passes, a resize; it knows nothing of the method. No graphics-API types here.
#pragma once

#include "fluid/backend.h"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fluid {

// The surface mesh's buffers as a GPU backend holds them: the plan's capacities to begin with
// (SurfaceParams::vertex_capacity, triangle_capacity), grown by run_surface when a mesh does not
// fit. The plan stays as built; these are uploaded with its parameters and size the Vertices and
// Indices buffers.
struct MeshCapacity {
  std::uint32_t vertices = 0;   // SurfaceVertex the Vertices buffer holds
  std::uint32_t triangles = 0;  // triangles the Indices buffer holds, 3 indices each
  // The plan's resource `id` as the device holds it: the mesh's buffers at these capacities, the
  // others as planned.
  BufferDesc held(const Plan& plan, ResourceId id) const;
};

class GpuBackend : public Backend {
 public:
  const Plan& plan() const final { return plan_; }
  void set_state(const State& state) final;
  State get_state() final;
  Snapshot snapshot() final;
  std::vector<double> warm_starts() final;
  void emit(const std::vector<Particle>& fresh) final;
  void run_passes(std::size_t begin, std::size_t end) final;
  StepScalars step() final;
  void set_dt_cap(double seconds) final;  // the parameter block's dt_max, uploaded
  SurfaceMesh extract_surface() final;
  std::vector<PassTiming> pass_timings() const final { return timings_; }
  void reset_timings() final;
  bool has_raw_buffers() const final { return true; }
  std::vector<std::byte> read_buffer(ResourceId id) final { return download(id); }

 protected:
  // Lowers the plan's passes (with the registers build_plan assigned) with a timing slot each.
  // The device is made by the derived class's constructor, which must upload the initial state
  // (set_state(State{})) when it is ready.
  explicit GpuBackend(Plan plan);

  // ---- the device interface ----
  // Copies `bytes` into the resource at byte `offset` (a texture: all its texels, offset 0; a
  // parameter block: from its start; a sampler: nothing), visible to every later pass and readback.
  virtual void upload(ResourceId id, const std::vector<std::byte>& bytes, std::uint64_t offset = 0) = 0;
  // The resource's first `limit` bytes (all by default; a texture: its texels, rows packed).
  virtual std::vector<std::byte> download(ResourceId id, std::optional<std::uint64_t> limit = std::nullopt) = 0;
  // Runs lowered passes [begin, end) in order, each seeing the writes of the ones before, waits
  // for them, and adds each pass's GPU time to timings()[i].
  virtual void run(std::size_t begin, std::size_t end) = 0;
  // The whole step: run(0, n_step_passes()) unless the device replays a step it recorded.
  virtual void run_step() { run(0, n_step_passes_); }
  // The step's scalars after run_step(): read back from the Step buffer unless the device copied
  // them out already.
  virtual gpu::StepState step_state();
  // Buffer `id` made `count` elements long (its contents lost) and every pass's binding of it
  // renewed; mesh_capacity() holds the new count already.
  virtual void resize(ResourceId id, std::uint64_t count) = 0;

  // ---- for the device ----
  const MeshCapacity& mesh_capacity() const { return mesh_; }
  const std::vector<PassDesc>& lowered() const { return lowered_; }
  std::size_t n_step_passes() const { return n_step_passes_; }
  std::vector<PassTiming>& timings() { return timings_; }
  std::uint32_t n_active() const { return n_active_; }
  // The bytes set_state uploads into resource `id`: the state's, the plan's inputs, the
  // parameters with the mesh's capacities, the mesh's buffers zeroed at their held size.
  std::vector<std::byte> packed(ResourceId id, const State& state) const;
  // The surface passes, the mesh buffers grown by a quarter beyond the need and the last pass
  // run again when the mesh did not fit; the mesh's counts. `caller` names the call in errors.
  gpu::SurfaceCounts run_surface(const char* caller);

 private:
  const Plan plan_;
  MeshCapacity mesh_;
  std::vector<PassDesc> lowered_;  // the step's passes, then the surface passes
  std::size_t n_step_passes_ = 0;
  std::vector<PassTiming> timings_;  // one per lowered pass; a device may add its own after them
  std::uint32_t n_active_ = 0;       // host mirror of StepState::n_active
  double dt_cap_;                    // set_dt_cap's, kDtMax until set
};

}  // namespace fluid
