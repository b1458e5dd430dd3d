// vulkan_backend.cpp - lowering of a Plan to Vulkan compute.
//
// Resources come from the plan's resource list (buffers; the terrain's maps as sampled images
// and their sampler), pipelines and descriptor sets from its pass list; nothing here knows the
// method. The step's command buffers are recorded once (again when a DFSPH solve's recorded
// iterations change, record_step) and resubmitted: per pass, a timestamp, the dispatch, a
// timestamp, and one compute-to-compute memory barrier.
#include "vulkan_backend_impl.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <bit>
#include <cstring>
#include <mutex>
#include <optional>

namespace fluid {

namespace {

const char* device_type_name(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
    default: return "other";
  }
}

}  // namespace

VulkanBackend::Impl::Impl(const Plan& p, const MeshCapacity& m, const std::vector<PassDesc>& passes,
                          std::vector<PassTiming>& t, std::size_t n_step, const VulkanOptions& o)
    : plan(p), mesh(m), lowered(passes), timings(t), n_step_passes(n_step), options(o) {
  try {
    take_device();
    check_capacity();
    create_device();
    create_buffers();
    check_modules();
    create_pipelines();
    if (gs_supported) create_geometry_pipeline();
    record_step();
  } catch (...) {
    release();  // a throwing constructor runs no destructor
    throw;
  }
}

VulkanBackend::Impl::~Impl() { release(); }

void VulkanBackend::Impl::release() {
  if (device) {
    // After a timeout or a lost device, waiting for idle could block for ever.
    if (!context->lost()) vkDeviceWaitIdle(device);
    for (auto& p : pipelines) {
      vkDestroyPipeline(device, p.pipeline, alloc);
      vkDestroyPipelineLayout(device, p.layout, alloc);
      vkDestroyDescriptorSetLayout(device, p.set_layout, alloc);
    }
    for (auto m : modules) vkDestroyShaderModule(device, m, alloc);
    vkDestroyPipeline(device, gs.pipeline, alloc);
    vkDestroyPipelineLayout(device, gs.layout, alloc);
    vkDestroyDescriptorSetLayout(device, gs.set_layout, alloc);
    vkDestroyFramebuffer(device, gs_framebuffer, alloc);
    vkDestroyPipeline(device, draw_pipeline, alloc);
    vkDestroyRenderPass(device, draw_pass, alloc);
    vkDestroyRenderPass(device, gs_pass, alloc);
    vkDestroyQueryPool(device, xfb_query, alloc);
    destroy(xfb);
    vkDestroyDescriptorPool(device, descriptor_pool, alloc);
    for (auto& b : buffers) destroy(b);
    for (auto& t : textures) destroy(t);
    for (auto& smp : samplers) vkDestroySampler(device, smp, alloc);
    destroy(staging);
    destroy(step_out);
    vkDestroyQueryPool(device, queries, alloc);
    vkDestroyFence(device, fence, alloc);
    vkDestroyCommandPool(device, pool, alloc);
  }
  pipelines.clear();
  modules.clear();
  device = VK_NULL_HANDLE;
}

// The shared device (vulkan_context.h): the plan's work needs only its compute queue.
void VulkanBackend::Impl::take_device() {
  context = context_or_new(options.context, options.validation, options.device_index, "fluidsim");
  physical = context->physical_device();
  props = context->properties();
  mem_props = context->memory_properties();
  queue_family = context->queue_family();
  timestamp_bits = context->timestamp_bits();
  device = context->device();
  alloc = context->allocator();
  queue = context->queue();
  // (volk's global device functions, which this backend calls, are the context's device's.)
  volkLoadDevice(device);
}

// The scene must fit the device: checked against its limits before anything is allocated.
void VulkanBackend::Impl::check_capacity() const {
  VkDeviceSize total = 0, largest = 0;
  for (const auto& b : plan.buffers) {
    largest = std::max<VkDeviceSize>(largest, b.bytes());
    total += b.bytes();
    if (b.kind == ResourceKind::Texture2D) check_texture(b);
    if (!b.is_buffer()) continue;
    const VkDeviceSize limit =
        b.kind == ResourceKind::Uniform ? props.limits.maxUniformBufferRange : props.limits.maxStorageBufferRange;
    if (b.bytes() > limit)
      throw DeviceCapacityError("scene too large for the device '" + std::string(props.deviceName) + "': buffer '" +
                                b.name + "' needs " + std::to_string(b.bytes()) + " bytes, the device allows " +
                                std::to_string(limit) + " per buffer (fewer particles or a coarser grid)");
    // A typed buffer's views (R32_SFLOAT and R32G32B32A32_SFLOAT texel buffers, which every
    // Vulkan device reads and writes) must fit maxTexelBufferElements.
    for (const auto& pass : lowered)
      for (const Binding& x : pass.bindings)
        if (x.buffer == b.id && b.kind == ResourceKind::Typed &&
            b.texels(view_format(x, b)) > props.limits.maxTexelBufferElements)
          throw DeviceCapacityError(
              "scene too large for the device '" + std::string(props.deviceName) + "': buffer '" + b.name +
              "' is viewed as " + std::to_string(b.texels(view_format(x, b))) + " texels, the device allows " +
              std::to_string(props.limits.maxTexelBufferElements) + " per texel buffer view (fewer particles)");
  }
  total += largest;  // the staging buffer
  VkDeviceSize heap = 0;
  for (std::uint32_t i = 0; i < mem_props.memoryHeapCount; ++i)
    if (mem_props.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
      heap = std::max(heap, mem_props.memoryHeaps[i].size);
  if (heap > 0 && total > heap)
    throw DeviceCapacityError("scene too large for the device '" + std::string(props.deviceName) + "': it needs " +
                              std::to_string(total) + " bytes of buffers, the device heap holds " +
                              std::to_string(heap));
  for (const auto& pass : lowered) {
    const std::uint64_t groups = plan.groups(pass);
    if (groups > props.limits.maxComputeWorkGroupCount[0])
      throw DeviceCapacityError("scene too large for the device: pass '" + pass.name + "' needs " +
                                std::to_string(groups) + " work groups, the device allows " +
                                std::to_string(props.limits.maxComputeWorkGroupCount[0]));
  }
}

// A texture must fit the device's 2D images, in a format it samples with optimal tiling (and
// copies to and from, for uploads and read_buffer).
void VulkanBackend::Impl::check_texture(const BufferDesc& b) const {
  const std::uint32_t limit = props.limits.maxImageDimension2D;
  if (b.width > limit || b.height > limit)
    throw DeviceCapacityError("scene too large for the device '" + std::string(props.deviceName) + "': texture '" +
                              b.name + "' has " + std::to_string(b.width) + " x " + std::to_string(b.height) +
                              " texels, the device allows " + std::to_string(limit) + " per axis (a coarser map)");
  const VkFormat format = vk_format(b.format);
  VkFormatProperties fp{};
  vkGetPhysicalDeviceFormatProperties(physical, format, &fp);
  const VkFormatFeatureFlags need =
      VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT | VK_FORMAT_FEATURE_TRANSFER_DST_BIT | VK_FORMAT_FEATURE_TRANSFER_SRC_BIT;
  if ((fp.optimalTilingFeatures & need) != need)
    throw VulkanError("the device '" + std::string(props.deviceName) + "' cannot sample texture '" + b.name +
                      "': format " + vk_format_name(format) + " (" + format_name(b.format) +
                      ") with optimal tiling lacks" +
                      ((fp.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT) ? "" : " SAMPLED_IMAGE") +
                      ((fp.optimalTilingFeatures & VK_FORMAT_FEATURE_TRANSFER_DST_BIT) ? "" : " TRANSFER_DST") +
                      ((fp.optimalTilingFeatures & VK_FORMAT_FEATURE_TRANSFER_SRC_BIT) ? "" : " TRANSFER_SRC"));
}

void VulkanBackend::Impl::create_device() {
  // The geometry-shader route needs two optional features; without them only it is missing.
  gs_supported = plan.has_surface() && context->geometry_route();
  gs_missing = context->geometry_missing();

  VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pci.queueFamilyIndex = queue_family;
  VK_CHECK(vkCreateCommandPool(device, &pci, alloc, &pool));
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = pool;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  segments.resize(plan.loops.size() + 1);
  continuations.resize(plan.loops.size());
  for (StepSegment& seg : segments) VK_CHECK(vkAllocateCommandBuffers(device, &ai, &seg.cmd));
  for (StepSegment& seg : continuations) VK_CHECK(vkAllocateCommandBuffers(device, &ai, &seg.cmd));
  loop_iterations.assign(plan.loops.size(), std::min(plan.scene.fluid.max_iterations, kFirstIterations));
  recent_most.assign(plan.loops.size(), 0);
  VK_CHECK(vkAllocateCommandBuffers(device, &ai, &once_cmd));
  VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VK_CHECK(vkCreateFence(device, &fci, alloc, &fence));
  // The most dispatches the segments can hold: every loop at max_iterations, and the continuations.
  std::size_t most = plan.step_sequence().size();
  for (const PassLoop& loop : plan.loops) most += (loop.end - loop.begin) * kContinuation;
  if (timestamp_bits > 0) {
    VkQueryPoolCreateInfo qci{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qci.queryType = VK_QUERY_TYPE_TIMESTAMP;
    // Pairs for the lowered passes run one by one (2 i), the geometry route's (the last of
    // those), then one pair a dispatch of the recorded step's segments (step_query_base).
    step_query_base = static_cast<std::uint32_t>(2 * (lowered.size() + 1));
    qci.queryCount = step_query_base + static_cast<std::uint32_t>(2 * most);
    VK_CHECK(vkCreateQueryPool(device, &qci, alloc, &queries));
  }
}

void VulkanBackend::Impl::compute_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags src_access,
                                          VkPipelineStageFlags dst, VkAccessFlags dst_access) {
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = src_access;
  mb.dstAccessMask = dst_access;
  vkCmdPipelineBarrier(cmd, src, dst, 0, 1, &mb, 0, nullptr, 0, nullptr);
}

// Lowered pass i between timestamps q and q + 1, then a barrier before whatever follows.
void VulkanBackend::Impl::record_dispatch(VkCommandBuffer cmd, std::size_t i, std::uint32_t q) {
  const auto& pass = lowered[i];
  const auto& p = pipelines[i];
  if (queries) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries, q);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.pipeline);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.layout, 0, 1, &p.set, 0, nullptr);
  if (pass.domain == Domain::MarkedBricks)
    vkCmdDispatchIndirect(cmd, buf(ResourceId::SurfCounts).buffer, offsetof(gpu::SurfaceCounts, dispatch));
  else if (pass.domain == Domain::SolveParticles)
    vkCmdDispatchIndirect(cmd, buf(ResourceId::Solve).buffer, offsetof(gpu::SolveState, dispatch));
  else if (pass.domain == Domain::SolveCheck)
    vkCmdDispatchIndirect(cmd, buf(ResourceId::Solve).buffer, offsetof(gpu::SolveState, check));
  else if (pass.domain == Domain::SolveCells)
    vkCmdDispatchIndirect(cmd, buf(ResourceId::Solve).buffer, offsetof(gpu::SolveState, cells));
  else vkCmdDispatch(cmd, plan.groups(pass), 1, 1);
  if (queries) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries, q + 1);
  compute_barrier(
      cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
      VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
          VK_ACCESS_INDIRECT_COMMAND_READ_BIT);
}

// Passes [begin, end) of `lowered` (the step's are [0, n_step_passes)), each once.
void VulkanBackend::Impl::record_passes(VkCommandBuffer cmd, std::size_t begin, std::size_t end) {
  if (queries)
    vkCmdResetQueryPool(cmd, queries, static_cast<std::uint32_t>(2 * begin),
                        static_cast<std::uint32_t>(2 * (end - begin)));
  for (std::size_t i = begin; i < end; ++i) record_dispatch(cmd, i, static_cast<std::uint32_t>(2 * i));
  copy_step_out(cmd);
}

void VulkanBackend::Impl::copy_step_out(VkCommandBuffer cmd) {
  // The step scalars to host-visible memory, so that step() can return dt without a transfer;
  // with DFSPH the solve's state after them (run_step reads it after a solve's segment).
  VkBufferCopy region{0, 0, sizeof(gpu::StepState)};
  vkCmdCopyBuffer(cmd, buf(ResourceId::Step).buffer, step_out.buffer, 1, &region);
  if (plan.has_dfsph()) {
    VkBufferCopy solve{0, sizeof(gpu::StepState), sizeof(gpu::SolveState)};
    vkCmdCopyBuffer(cmd, buf(ResourceId::Solve).buffer, step_out.buffer, 1, &solve);
  }
  compute_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                  VK_ACCESS_HOST_READ_BIT);
}

// The step as recorded segments (vulkan_backend_impl.h, StepSegment): without a DFSPH solve one,
// its passes in order; with them, one up to the end of each solve's first `iterations[l]`
// iterations, and one for the rest. After a solve's segment the host reads the solve's state
// (copied out with the step's scalars) and, while the device's check has not stopped it,
// submits `kContinuation` more iterations. The device decides when a solve ends, as with all of
// its max_iterations recorded (the CPU reference's and Direct3D 11's step): the same results,
// without the empty dispatches that cost lavapipe about 0.1 ms each.
void VulkanBackend::Impl::record_step() {
  const auto record = [&](StepSegment& seg, std::uint32_t& query) {
    seg.query_base = query;
    query += static_cast<std::uint32_t>(2 * seg.sequence.size());
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    VK_CHECK(vkResetCommandBuffer(seg.cmd, 0));
    VK_CHECK(vkBeginCommandBuffer(seg.cmd, &bi));
    if (queries && !seg.sequence.empty())
      vkCmdResetQueryPool(seg.cmd, queries, seg.query_base, static_cast<std::uint32_t>(2 * seg.sequence.size()));
    for (std::size_t k = 0; k < seg.sequence.size(); ++k)
      record_dispatch(seg.cmd, seg.sequence[k], seg.query_base + static_cast<std::uint32_t>(2 * k));
    copy_step_out(seg.cmd);
    VK_CHECK(vkEndCommandBuffer(seg.cmd));
  };
  std::uint32_t query = step_query_base;
  std::size_t next = 0;  // the first pass not yet in a segment
  for (std::size_t l = 0; l <= plan.loops.size(); ++l) {
    StepSegment& seg = segments[l];
    seg.sequence.clear();
    const std::size_t end = l < plan.loops.size() ? plan.loops[l].begin : n_step_passes;
    for (; next < end; ++next) seg.sequence.push_back(next);
    if (l < plan.loops.size()) {
      const PassLoop& loop = plan.loops[l];
      for (std::uint32_t k = 0; k < loop_iterations[l]; ++k)
        for (std::size_t j = loop.begin; j < loop.end; ++j) seg.sequence.push_back(j);
      next = loop.end;
    }
    record(seg, query);
  }
  for (std::size_t l = 0; l < plan.loops.size(); ++l) {
    StepSegment& seg = continuations[l];
    seg.sequence.clear();
    for (std::uint32_t k = 0; k < kContinuation; ++k)
      for (std::size_t j = plan.loops[l].begin; j < plan.loops[l].end; ++j) seg.sequence.push_back(j);
    record(seg, query);
  }
}

// A segment's timestamps: each dispatch's time to its pass; a pass's run counted once a step (seen).
void VulkanBackend::Impl::collect_segment_timings(const StepSegment& seg, std::vector<bool>& seen) {
  if (!queries || seg.sequence.empty()) return;
  const auto count = static_cast<std::uint32_t>(2 * seg.sequence.size());
  std::vector<std::uint64_t> ts(count);
  VK_CHECK(vkGetQueryPoolResults(device, queries, seg.query_base, count, ts.size() * sizeof(std::uint64_t), ts.data(),
                                 sizeof(std::uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  const std::uint64_t mask = timestamp_bits >= 64 ? ~0ull : ((1ull << timestamp_bits) - 1);
  for (std::size_t k = 0; k < seg.sequence.size(); ++k) {
    const std::size_t i = seg.sequence[k];
    const std::uint64_t ticks = ((ts[2 * k + 1] & mask) - (ts[2 * k] & mask)) & mask;
    timings[i].total_ms += static_cast<double>(ticks) * props.limits.timestampPeriod * 1e-6;
    if (!seen[i]) timings[i].runs += 1, seen[i] = true;
  }
}

void VulkanBackend::Impl::run_step() {
  std::vector<bool> seen(n_step_passes, false);
  bool rerecord = false;
  for (std::size_t l = 0; l < segments.size(); ++l) {
    submit_and_wait(segments[l].cmd);
    collect_segment_timings(segments[l], seen);
    if (l >= plan.loops.size()) continue;
    gpu::SolveState solve;
    std::memcpy(&solve, static_cast<const std::byte*>(step_out.mapped) + sizeof(gpu::StepState), sizeof solve);
    // The device's check stops the solve at max_iterations at the latest, so that this ends.
    for (std::uint32_t guard = 0; solve.dispatch.x != 0 && guard <= plan.scene.fluid.max_iterations; ++guard) {
      submit_and_wait(continuations[l].cmd);
      collect_segment_timings(continuations[l], seen);
      std::memcpy(&solve, static_cast<const std::byte*>(step_out.mapped) + sizeof(gpu::StepState), sizeof solve);
    }
    // The recorded iterations follow the solve: one more than it took when it ran past them; down
    // to one more than the most of the last kAdaptSteps steps when that is fewer.
    std::uint32_t& rec = loop_iterations[l];
    const std::uint32_t want = std::min(plan.scene.fluid.max_iterations, solve.iteration + 1);
    recent_most[l] = std::max(recent_most[l], want);
    if (want > rec) rec = want, rerecord = true;
  }
  if (++steps_since_adapt == kAdaptSteps) {
    for (std::size_t l = 0; l < plan.loops.size(); ++l) {
      if (recent_most[l] < loop_iterations[l]) loop_iterations[l] = recent_most[l], rerecord = true;
      recent_most[l] = 0;
    }
    steps_since_adapt = 0;
  }
  if (rerecord) record_step();
}

void VulkanBackend::Impl::submit_and_wait(VkCommandBuffer cmd) {
  if (options.lose_device_at && ++submissions == *options.lose_device_at) {
    context->lost() = true;
    throw VulkanError("the Vulkan device '" + std::string(props.deviceName) +
                      "' was lost during a submission: vkQueueSubmit returned VK_ERROR_DEVICE_LOST (injected, "
                      "VulkanOptions::lose_device_at)");
  }
  vk::submit_and_wait({vkResetFences, vkQueueSubmit, vkWaitForFences}, device, queue, cmd, fence, options.timeout_s,
                      "a submission", props.deviceName, context->lost());
}

// One timestamp pair at queries q, q + 1 added to timings[t].
void VulkanBackend::Impl::collect_timing_at(std::uint32_t q, std::size_t t) {
  std::array<std::uint64_t, 2> ts{};
  VK_CHECK(vkGetQueryPoolResults(device, queries, q, 2, sizeof ts, ts.data(), sizeof(std::uint64_t),
                                 VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  const std::uint64_t mask = timestamp_bits >= 64 ? ~0ull : ((1ull << timestamp_bits) - 1);
  timings[t].total_ms +=
      static_cast<double>(((ts[1] & mask) - (ts[0] & mask)) & mask) * props.limits.timestampPeriod * 1e-6;
  timings[t].runs += 1;
}

void VulkanBackend::Impl::collect_timings(std::size_t begin, std::size_t end) {
  if (!queries || begin >= end) return;
  const auto count = static_cast<std::uint32_t>(2 * (end - begin));
  std::vector<std::uint64_t> ts(count);
  VK_CHECK(vkGetQueryPoolResults(device, queries, static_cast<std::uint32_t>(2 * begin), count,
                                 ts.size() * sizeof(std::uint64_t), ts.data(), sizeof(std::uint64_t),
                                 VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  const std::uint64_t mask = timestamp_bits >= 64 ? ~0ull : ((1ull << timestamp_bits) - 1);
  for (std::size_t i = begin; i < end; ++i) {
    const std::uint64_t t0 = ts[2 * (i - begin)] & mask, t1 = ts[2 * (i - begin) + 1] & mask;
    const std::uint64_t ticks = (t1 - t0) & mask;  // modulo the valid bits: survives a wrap
    timings[i].total_ms += static_cast<double>(ticks) * props.limits.timestampPeriod * 1e-6;
    timings[i].runs += 1;
  }
}

VulkanBackend::VulkanBackend(Plan plan, const VulkanOptions& options)
    : GpuBackend(std::move(plan)),
      impl_(
          std::make_unique<Impl>(GpuBackend::plan(), mesh_capacity(), lowered(), timings(), n_step_passes(), options)) {
  set_state(State{});
}
VulkanBackend::~VulkanBackend() = default;

std::string VulkanBackend::name() const { return "vulkan"; }

std::string VulkanBackend::device_name() const {
  const auto& p = impl_->props;
  return std::string(p.deviceName) + " (" + device_type_name(p.deviceType) + ", Vulkan " +
         std::to_string(VK_API_VERSION_MAJOR(p.apiVersion)) + "." + std::to_string(VK_API_VERSION_MINOR(p.apiVersion)) +
         ")";
}

// ---- the device interface (gpu_backend.h) ----

void VulkanBackend::upload(ResourceId id, const std::vector<std::byte>& bytes, std::uint64_t offset) {
  impl_->upload(id, bytes, offset);
}

std::vector<std::byte> VulkanBackend::download(ResourceId id, std::optional<std::uint64_t> limit) {
  return impl_->download(id, limit);
}

void VulkanBackend::run(std::size_t begin, std::size_t end) {
  impl_->run_once([&](VkCommandBuffer cmd) { impl_->record_passes(cmd, begin, end); });
  impl_->collect_timings(begin, end);
}

void VulkanBackend::run_step() {  // the recorded step, which also copies its scalars out
  impl_->run_step();
}

gpu::StepState VulkanBackend::step_state() {
  gpu::StepState st;
  std::memcpy(&st, impl_->step_out.mapped, sizeof(st));
  return st;
}

void VulkanBackend::resize(ResourceId id, std::uint64_t count) { impl_->resize_buffer(id, count); }

SurfaceMesh VulkanBackend::surface_geometry_shader() { return impl_->surface_geometry_shader(); }
bool VulkanBackend::has_geometry_shader_route() const { return impl_->gs_supported; }
Image VulkanBackend::draw_surface_geometry_shader(const glm::dmat4& view_proj, std::uint32_t width,
                                                  std::uint32_t height, const std::array<float, 4>& background) {
  return impl_->draw_surface_geometry_shader(view_proj, width, height, background);
}

const std::shared_ptr<VulkanContext>& VulkanBackend::context() const { return impl_->context; }
Backend::DeviceBuffers VulkanBackend::surface_on_device() {
  const gpu::SurfaceCounts counts = run_surface("surface_on_device");
  DeviceBuffers out = particles_on_device();
  out.vertices = impl_->handle(ResourceId::Vertices);
  out.indices = impl_->handle(ResourceId::Indices);
  out.vertex_count = counts.n_vertices;
  out.index_count = 3u * counts.n_triangles;
  out.draw_args = impl_->handle(ResourceId::SurfCounts);
  out.draw_args_offset = offsetof(gpu::SurfaceCounts, draw_indexed);
  return out;
}

Backend::DeviceBuffers VulkanBackend::particles_on_device() {
  DeviceBuffers out;
  out.particles = impl_->handle(ResourceId::Particles);
  out.particle_count = n_active();
  return out;
}

std::vector<std::string> VulkanBackend::validation_messages() const { return impl_->context->validation_messages(); }

}  // namespace fluid
