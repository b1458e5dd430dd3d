// gpu_backend.cpp - the host side both GPU backends share (gpu_backend.h).
#include "fluid/gpu_backend.h"

#include "fluid/layout.h"
#include "fluid/policy.h"

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstring>
#include <stdexcept>

namespace fluid {

BufferDesc MeshCapacity::held(const Plan& plan, ResourceId id) const {
  BufferDesc d = plan.buffer(id);
  if (id == ResourceId::Vertices) d.count = vertices;
  if (id == ResourceId::Indices) d.count = 3ull * triangles;
  return d;
}

GpuBackend::GpuBackend(Plan plan)
    : plan_(std::move(plan)),
      mesh_{plan_.params.surface.vertex_capacity, plan_.params.surface.triangle_capacity},
      dt_cap_(kDtMax) {
  lowered_ = plan_.passes;
  n_step_passes_ = lowered_.size();
  lowered_.insert(lowered_.end(), plan_.surface_passes.begin(), plan_.surface_passes.end());
  for (const PassDesc& pass : lowered_) timings_.push_back({pass.name, 0.0, 0});
}

std::vector<std::byte> GpuBackend::packed(ResourceId id, const State& state) const {
  if (id == ResourceId::Vertices || id == ResourceId::Indices)
    return std::vector<std::byte>(mesh_.held(plan_, id).bytes(), std::byte{0});
  std::vector<std::byte> bytes = pack_buffer(plan_, state, id);
  if (id == ResourceId::Params) {
    gpu::SurfaceParams sp = plan_.params.surface;
    sp.vertex_capacity = mesh_.vertices;
    sp.triangle_capacity = mesh_.triangles;
    std::memcpy(bytes.data() + offsetof(gpu::SimParams, surface), &sp, sizeof sp);
    const auto dt_max = static_cast<float>(dt_cap_);
    std::memcpy(bytes.data() + offsetof(gpu::SimParams, dt_max), &dt_max, sizeof dt_max);
  }
  return bytes;
}

void GpuBackend::set_dt_cap(double seconds) {
  check_dt_cap(seconds);
  dt_cap_ = seconds;
  upload(ResourceId::Params, packed(ResourceId::Params, State{}));
}

void GpuBackend::set_state(const State& state) {
  check_state_fits(plan_, state);
  for (const BufferDesc& d : plan_.buffers) upload(d.id, packed(d.id, state));
  n_active_ = state.step.n_active;
}

State GpuBackend::get_state() {
  State s;
  for (const BufferDesc& d : plan_.buffers)  // textures, samplers and the mesh hold no state
    if (d.is_buffer() && d.id != ResourceId::Vertices && d.id != ResourceId::Indices)
      unpack_buffer(plan_, d.id, download(d.id), s);
  return s;
}

Snapshot GpuBackend::snapshot() {
  State s;
  for (ResourceId id : {ResourceId::Particles, ResourceId::Density, ResourceId::Pressure, ResourceId::Step})
    unpack_buffer(plan_, id, download(id), s);
  const std::size_t live = std::min<std::size_t>(s.step.n_active, s.particles.size());
  s.particles.resize(live), s.density.resize(live), s.pressure.resize(live);
  return {std::move(s.particles), std::move(s.density), std::move(s.pressure), s.step};
}

std::vector<double> GpuBackend::warm_starts() {
  if (!plan_.has_dfsph()) return {};
  State s;
  for (ResourceId id : {ResourceId::Step, ResourceId::DfsphWarm}) unpack_buffer(plan_, id, download(id), s);
  s.dfsph_warm.resize(2 * std::min<std::size_t>(s.step.n_active, s.dfsph_warm.size() / 2));
  return std::move(s.dfsph_warm);
}

void GpuBackend::emit(const std::vector<Particle>& fresh) {
  if (fresh.empty()) return;
  upload(ResourceId::Particles, pack_emitted(plan_, fresh, n_active_),
         std::uint64_t{n_active_} * sizeof(gpu::Particle));
  const std::uint32_t after = n_active_ + static_cast<std::uint32_t>(fresh.size());
  std::vector<std::byte> count(sizeof after);
  std::memcpy(count.data(), &after, sizeof after);
  upload(ResourceId::Step, count, offsetof(gpu::StepState, n_active));
  n_active_ = after;
}

void GpuBackend::run_passes(std::size_t begin, std::size_t end) {
  end = std::min(end, n_step_passes_);
  if (begin < end) run(begin, end);
}

gpu::StepState GpuBackend::step_state() {
  gpu::StepState st;
  std::memcpy(&st, download(ResourceId::Step).data(), sizeof st);
  return st;
}

StepScalars GpuBackend::step() {
  run_step();
  const gpu::StepState st = step_state();
  return step_scalars(st);
}

gpu::SurfaceCounts GpuBackend::run_surface(const char* caller) {
  if (plan_.surface_passes.empty())
    throw std::logic_error(std::string(caller) +
                           ": the plan has no surface passes (build it with PlanOptions::surface; through "
                           "fluid::Simulation, SimulationOptions::surface or the scene's output.surface)");
  const std::size_t begin = n_step_passes_, end = lowered_.size();
  run(begin, end);
  gpu::SurfaceCounts counts;
  std::memcpy(&counts, download(ResourceId::SurfCounts).data(), sizeof counts);
  if (counts.n_vertices > mesh_.vertices || counts.n_triangles > mesh_.triangles) {
    // Grow by a quarter beyond what is needed now, and generate again (the totals were exact).
    const auto grown = [](std::uint32_t need, std::uint32_t have) {
      return std::max(have, static_cast<std::uint32_t>(std::min<std::uint64_t>(need + need / 4u, 0x3fffffffu)));
    };
    mesh_.vertices = grown(counts.n_vertices, mesh_.vertices);
    mesh_.triangles = grown(counts.n_triangles, mesh_.triangles);
    resize(ResourceId::Vertices, mesh_.vertices);
    resize(ResourceId::Indices, 3ull * mesh_.triangles);
    upload(ResourceId::Params, packed(ResourceId::Params, State{}));
    run(end - 1, end);
  }
  return counts;
}

SurfaceMesh GpuBackend::extract_surface() {
  const gpu::SurfaceCounts counts = run_surface("extract_surface");
  const auto vbytes = download(ResourceId::Vertices, std::uint64_t{counts.n_vertices} * sizeof(gpu::SurfaceVertex));
  const auto ibytes = download(ResourceId::Indices, std::uint64_t{counts.n_triangles} * 3u * sizeof(std::uint32_t));
  SurfaceMesh mesh = unpack_surface(vbytes, ibytes);
  smooth_mesh(mesh, plan_.scene.surface.mesh_smoothing);
  return mesh;
}

void GpuBackend::reset_timings() {
  for (PassTiming& t : timings_) t.total_ms = 0.0, t.runs = 0;
}

}  // namespace fluid
