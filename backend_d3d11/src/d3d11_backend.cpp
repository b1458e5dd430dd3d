// d3d11_backend.cpp - lowering of a Plan to Direct3D 11 compute.
//
// Resources come from the plan's resource list (structured and constant buffers; the terrain's
// maps as 2D textures and their sampler), shaders and their bindings from its pass list; nothing
// here knows the method. Per pass: a timestamp, the shader with its views bound at the plan's
// registers (Binding::reg: Access::Read -> SRV t<reg>, ReadWrite -> UAV u<reg>, the pass's UAVs
// numbered from u0, Uniform -> b0, Sampled -> a texture's SRV t<reg> or a sampler s<reg>), the dispatch, every
// view unbound again (so that no buffer is ever bound as SRV and UAV at once), a timestamp.
// D3D11 orders dependent dispatches itself: no barriers.
#include "d3d11_backend_impl.h"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <thread>
#include <utility>

namespace fluid {

namespace {

std::string utf8(const wchar_t* w) {
  const int n = WideCharToMultiByte(CP_UTF8, 0, w, -1, nullptr, 0, nullptr, nullptr);
  if (n <= 1) return {};
  std::string s(static_cast<std::size_t>(n - 1), '\0');
  WideCharToMultiByte(CP_UTF8, 0, w, -1, s.data(), n, nullptr, nullptr);
  return s;
}

const char* level_name(D3D_FEATURE_LEVEL l) {
  switch (l) {
    case D3D_FEATURE_LEVEL_11_1: return "11_1";
    case D3D_FEATURE_LEVEL_11_0: return "11_0";
    case D3D_FEATURE_LEVEL_10_1: return "10_1";
    case D3D_FEATURE_LEVEL_10_0: return "10_0";
    default: return l > D3D_FEATURE_LEVEL_11_1 ? "12_x" : "9_x";
  }
}

// The plan's register limits (plan.h, assign_registers) are Direct3D 11's at feature level 11_0.
static_assert(kMaxUavRegisters == D3D11_PS_CS_UAV_REGISTER_COUNT);
static_assert(kMaxSrvRegisters == D3D11_COMMONSHADER_INPUT_RESOURCE_SLOT_COUNT);
static_assert(kMaxSamplerRegisters == D3D11_COMMONSHADER_SAMPLER_SLOT_COUNT);

}  // namespace

// (The registers are the binding lists', within feature level 11_0's: build_plan sets them.)
D3D11Backend::Impl::Impl(const Plan& p, const MeshCapacity& m, const std::vector<PassDesc>& passes,
                         std::vector<PassTiming>& t, std::size_t n_step, const D3D11Options& o)
    : plan(p), mesh(m), lowered(passes), timings(t), n_step_passes(n_step), options(o) {
  if (plan.has_surface()) timings.push_back({plan.surface_geometry.name, 0.0, 0});
  create_device();
  check_capacity();
  create_buffers();
  create_shaders();
  create_queries();
}

// The host's device (D3D11Options::host_device), referenced, not made.
void D3D11Backend::Impl::adopt_device() {
  if (options.warp || options.adapter_index >= 0)
    throw std::invalid_argument(
        "D3D11: a host device (D3D11Options::host_device) is not to be combined with WARP or "
        "an adapter index");
  options.host_device->AddRef();
  device.reset(options.host_device);
  if (options.host_context) {
    Com<ID3D11Device> owner;
    options.host_context->GetDevice(owner.put());
    if (owner.get() != device.get()) throw std::invalid_argument("D3D11: host_context is not a context of host_device");
    if (options.host_context->GetType() != D3D11_DEVICE_CONTEXT_IMMEDIATE)
      throw std::invalid_argument("D3D11: host_context must be the device's immediate context, not a deferred one");
    options.host_context->AddRef();
    ctx.reset(options.host_context);
  } else {
    device->GetImmediateContext(ctx.put());
  }
  level = device->GetFeatureLevel();
}

void D3D11Backend::Impl::create_device() {
  if (options.host_device) {
    adopt_device();
  } else {
    make_device();
  }
  describe_device();
}

void D3D11Backend::Impl::make_device() {
  Com<IDXGIAdapter1> adapter;
  D3D_DRIVER_TYPE type = options.warp ? D3D_DRIVER_TYPE_WARP : D3D_DRIVER_TYPE_HARDWARE;
  std::string which = options.warp ? "the WARP device" : "the default hardware adapter";
  if (options.adapter_index >= 0) {
    if (options.warp) throw std::invalid_argument("D3D11: choose either WARP or an adapter index, not both");
    Com<IDXGIFactory1> factory;
    const HRESULT fh = CreateDXGIFactory1(__uuidof(IDXGIFactory1), reinterpret_cast<void**>(factory.put()));
    if (FAILED(fh)) throw NoD3D11DeviceError("no DXGI: CreateDXGIFactory1 failed: " + d3d::hresult_text(fh));
    const HRESULT eh = factory->EnumAdapters1(static_cast<UINT>(options.adapter_index), adapter.put());
    if (eh == DXGI_ERROR_NOT_FOUND) {
      std::string list;
      Com<IDXGIAdapter1> a;
      for (UINT i = 0; factory->EnumAdapters1(i, a.put()) == S_OK; ++i) {
        DXGI_ADAPTER_DESC1 d{};
        D3D_CHECK(a->GetDesc1(&d));
        list += (list.empty() ? "" : ", ") + std::to_string(i) + ": " + utf8(d.Description);
      }
      throw NoD3D11DeviceError("no DXGI adapter " + std::to_string(options.adapter_index) + " (the machine has " +
                               (list.empty() ? std::string("none") : list) + ")");
    }
    D3D_CHECK(eh);
    type = D3D_DRIVER_TYPE_UNKNOWN;  // required with an explicit adapter
    which = "adapter " + std::to_string(options.adapter_index);
  }
  const UINT flags = options.debug_layer ? UINT{D3D11_CREATE_DEVICE_DEBUG} : 0u;
  // Feature level 11_0, the paper's hardware class (8 UAV registers; the plan keeps every pass
  // within them, assign_registers). Asked for alone: nothing of 11_1 is used, and a device
  // that reports 11_1 with the 8 UAV slots of 11_0 (Wine's) then runs as what it is.
  const D3D_FEATURE_LEVEL levels[] = {D3D_FEATURE_LEVEL_11_0, D3D_FEATURE_LEVEL_10_1, D3D_FEATURE_LEVEL_10_0};
  const HRESULT hr = D3D11CreateDevice(adapter.get(), type, nullptr, flags, levels, 3, D3D11_SDK_VERSION, device.put(),
                                       &level, ctx.put());
  if (hr == DXGI_ERROR_SDK_COMPONENT_MISSING && options.debug_layer)
    throw NoD3D11DeviceError("D3D11CreateDevice with the debug layer failed: " + d3d::hresult_text(hr) +
                             "; the layer comes with the Windows optional feature 'Graphics Tools'");
  if (FAILED(hr))
    throw NoD3D11DeviceError("no Direct3D 11 device: D3D11CreateDevice on " + which + " failed: " +
                             d3d::hresult_text(hr) + (options.warp ? "" : " (try the WARP software device)"));
}

void D3D11Backend::Impl::describe_device() {
  Com<IDXGIDevice> dxgi;
  D3D_CHECK(device->QueryInterface(__uuidof(IDXGIDevice), reinterpret_cast<void**>(dxgi.put())));
  Com<IDXGIAdapter> a;
  D3D_CHECK(dxgi->GetAdapter(a.put()));
  DXGI_ADAPTER_DESC ad{};
  D3D_CHECK(a->GetDesc(&ad));
  adapter_name = utf8(ad.Description);
  if (level < D3D_FEATURE_LEVEL_11_0)
    throw NoD3D11DeviceError("the Direct3D 11 device '" + adapter_name + "' offers feature level " + level_name(level) +
                             " only; this backend needs 11_0 (cs_5_0 compute shaders with "
                             "read-write buffers)" +
                             (options.warp ? "" : "; try the WARP software device"));
  if (options.debug_layer) {
    const HRESULT qh = device->QueryInterface(__uuidof(ID3D11InfoQueue), reinterpret_cast<void**>(info_queue.put()));
    if (FAILED(qh) && options.host_device)
      throw std::invalid_argument(
          "D3D11: debug_layer asks for the host device's debug layer, but it was not made "
          "with D3D11_CREATE_DEVICE_DEBUG");
    D3D_CHECK(qh);
  }
}

// The scene must fit D3D11's limits: checked before anything is allocated.
void D3D11Backend::Impl::check_capacity() const {
  for (const auto& pass : lowered) {
    const std::uint64_t groups = plan.groups(pass);
    if (groups > D3D11_CS_DISPATCH_MAX_THREAD_GROUPS_PER_DIMENSION)
      throw D3D11Error("scene too large for Direct3D 11: pass '" + pass.name + "' needs " + std::to_string(groups) +
                       " thread groups, at most " + std::to_string(D3D11_CS_DISPATCH_MAX_THREAD_GROUPS_PER_DIMENSION) +
                       " are allowed (fewer particles or a coarser grid)");
  }
  for (const auto& b : plan.buffers) {
    if (b.is_buffer() && (b.element_size % 4 != 0 || b.bytes() > 0xffffffffull))
      throw D3D11Error("buffer '" + b.name + "' (" + std::to_string(b.count) + " x " + std::to_string(b.element_size) +
                       " B) cannot be a Direct3D 11 buffer: elements must be whole words, buffers below 4 GiB");
    // A typed buffer's views: at most 2^27 texels (its R32_FLOAT view has the most).
    constexpr std::uint64_t kMaxViewTexels = 1ull << D3D11_REQ_BUFFER_RESOURCE_TEXEL_COUNT_2_TO_EXP;
    if (b.kind == ResourceKind::Typed && b.texels(TexelFormat::R32Float) > kMaxViewTexels)
      throw D3D11Error("scene too large for Direct3D 11: buffer '" + b.name + "' is viewed as " +
                       std::to_string(b.texels(TexelFormat::R32Float)) + " R32_FLOAT texels, at most " +
                       std::to_string(kMaxViewTexels) + " a typed view (fewer particles)");
    constexpr std::uint32_t kMaxTexels = D3D11_REQ_TEXTURE2D_U_OR_V_DIMENSION;
    if (b.kind == ResourceKind::Texture2D && (b.width > kMaxTexels || b.height > kMaxTexels))
      throw D3D11Error("scene too large for Direct3D 11: texture '" + b.name + "' has " + std::to_string(b.width) +
                       " x " + std::to_string(b.height) + " texels, at most " + std::to_string(kMaxTexels) +
                       " per axis are allowed (a coarser map)");
  }
}

void D3D11Backend::Impl::create_shaders() {
  d3d::ShaderTable table(options);
  const auto bound = [&](const PassDesc& pass) {
    std::vector<d3d::BoundResource> out;
    for (const Binding& b : pass.bindings) {
      const BufferDesc& d = plan.buffer(b.buffer);
      out.push_back({d.kind, d.kind == ResourceKind::Storage ? stride_of(d) : 0u, texel_bytes(d.format) / 4u, d.name,
                     d.kind == ResourceKind::Typed ? view_format(b, d) : TexelFormat::None});
    }
    return out;
  };
  for (const auto& pass : lowered) {
    const auto code = table.code(pass.shader, "cs_5_0");
    const std::string origin = table.origin(pass.shader, "cs_5_0");
    d3d::check_resources(code, origin, pass, true, bound(pass));
    shaders.emplace_back();
    check(device->CreateComputeShader(code.data(), code.size(), nullptr, shaders.back().put()),
          call("ID3D11Device::CreateComputeShader", origin));
  }
  if (!plan.has_surface()) return;
  const PassDesc& gs = plan.surface_geometry;
  for (const auto& b : gs.bindings)
    if (b.access == Access::ReadWrite || plan.buffer(b.buffer).kind == ResourceKind::Sampler)
      throw D3D11Error("pass '" + gs.name + "' binds slot " + std::to_string(b.slot) +
                       " read-write or as a sampler; the geometry-shader route binds constant buffers and SRVs only");
  const auto vs = table.code(ShaderId::SurfacePoints, "vs_5_0");
  check(device->CreateVertexShader(vs.data(), vs.size(), nullptr, points_vs.put()),
        call("ID3D11Device::CreateVertexShader", table.origin(ShaderId::SurfacePoints, "vs_5_0")));
  const auto g = table.code(gs.shader, "gs_5_0");
  const std::string g_origin = table.origin(gs.shader, "gs_5_0");
  d3d::check_resources(g, g_origin, gs, false, bound(gs));
  // The captured vertex has the layout of SurfaceVertex (interop.h): two float4, 32 bytes.
  const D3D11_SO_DECLARATION_ENTRY decl[] = {{0, "SURFACE_POSITION", 0, 0, 4, 0}, {0, "SURFACE_NORMAL", 0, 0, 4, 0}};
  const UINT so_stride = sizeof(gpu::SurfaceVertex);
  check(device->CreateGeometryShaderWithStreamOutput(g.data(), g.size(), decl, 2, &so_stride, 1,
                                                     D3D11_SO_NO_RASTERIZED_STREAM, nullptr, surface_gs.put()),
        call("ID3D11Device::CreateGeometryShaderWithStreamOutput", g_origin));
  D3D11_QUERY_DESC qd{D3D11_QUERY_SO_STATISTICS, 0};
  check(device->CreateQuery(&qd, so_stats.put()), "ID3D11Device::CreateQuery (SO statistics)");
}

void D3D11Backend::Impl::create_queries() {
  D3D11_QUERY_DESC qd{D3D11_QUERY_TIMESTAMP_DISJOINT, 0};
  check(device->CreateQuery(&qd, disjoint.put()), "ID3D11Device::CreateQuery (timestamp disjoint)");
  qd.Query = D3D11_QUERY_TIMESTAMP;
  step_sequence = plan.step_sequence();
  stamps.resize(2 * (lowered.size() + 1) + 2 * step_sequence.size());
  for (auto& q : stamps) check(device->CreateQuery(&qd, q.put()), "ID3D11Device::CreateQuery (timestamp)");
}

// SurfCounts -> the indirect-arguments buffer (it was written by a pass as a structured UAV).
void D3D11Backend::Impl::copy_args() {
  const D3D11_BOX box{0, 0, 0, static_cast<UINT>(sizeof(gpu::SurfaceCounts)), 1, 1};
  ctx->CopySubresourceRegion(args.get(), 0, 0, 0, 0, buf(ResourceId::SurfCounts).buffer.get(), 0, &box);
}

void D3D11Backend::Impl::bind_cs(const Binding& b, bool bound) {
  Buffer& r = buf(b.buffer);
  if (b.access == Access::Uniform) {
    ID3D11Buffer* cb = bound ? r.buffer.get() : nullptr;
    ctx->CSSetConstantBuffers(b.reg, 1, &cb);
  } else if (b.access == Access::ReadWrite) {
    ID3D11UnorderedAccessView* v = !bound ? nullptr : typed(b) ? r.typed_uav.at(view(b)).get() : r.uav.get();
    ctx->CSSetUnorderedAccessViews(b.reg, 1, &v, nullptr);
  } else if (plan.buffer(b.buffer).kind == ResourceKind::Sampler) {
    ID3D11SamplerState* smp = bound ? r.sampler.get() : nullptr;
    ctx->CSSetSamplers(b.reg, 1, &smp);
  } else {
    ID3D11ShaderResourceView* v = !bound ? nullptr : typed(b) ? r.typed_srv.at(view(b)).get() : r.srv.get();
    ctx->CSSetShaderResources(b.reg, 1, &v);
  }
}

void D3D11Backend::Impl::dispatch(std::size_t i) {
  const PassDesc& pass = lowered[i];
  if (pass.domain == Domain::MarkedBricks) copy_args();  // before SurfCounts may be bound
  const bool solve =
      pass.domain == Domain::SolveParticles || pass.domain == Domain::SolveCheck || pass.domain == Domain::SolveCells;
  if (solve) {
    const D3D11_BOX box{0, 0, 0, static_cast<UINT>(sizeof(gpu::SolveState)), 1, 1};
    ctx->CopySubresourceRegion(solve_args.get(), 0, 0, 0, 0, buf(ResourceId::Solve).buffer.get(), 0, &box);
  }
  ctx->CSSetShader(shaders[i].get(), nullptr, 0);
  for (const Binding& b : pass.bindings) bind_cs(b, true);
  if (pass.domain == Domain::MarkedBricks) ctx->DispatchIndirect(args.get(), offsetof(gpu::SurfaceCounts, dispatch));
  else if (solve)
    ctx->DispatchIndirect(solve_args.get(), pass.domain == Domain::SolveCheck   ? offsetof(gpu::SolveState, check)
                                            : pass.domain == Domain::SolveCells ? offsetof(gpu::SolveState, cells)
                                                                                : offsetof(gpu::SolveState, dispatch));
  else ctx->Dispatch(plan.groups(pass), 1, 1);
  // Unbound at once: the next pass may bind any of these buffers the other way.
  for (const Binding& b : pass.bindings) bind_cs(b, false);
  ctx->CSSetShader(nullptr, nullptr, 0);
}

// Lowered passes [begin, end), each between two timestamps, all inside one disjoint query.
void D3D11Backend::Impl::run(std::size_t begin, std::size_t end) {
  if (begin >= end) return;
  ctx->Begin(disjoint.get());
  for (std::size_t i = begin; i < end; ++i) {
    ctx->End(stamps[2 * i].get());
    dispatch(i);
    ctx->End(stamps[2 * i + 1].get());
  }
  ctx->End(disjoint.get());
  collect_timings(begin, end);
}

// The step's passes in Plan::step_sequence's order, each dispatch between two timestamps of its
// own (after the lowered passes' and the geometry draw's); a pass's run counted once a step.
void D3D11Backend::Impl::run_step() {
  const std::size_t base = 2 * (lowered.size() + 1);
  ctx->Begin(disjoint.get());
  for (std::size_t k = 0; k < step_sequence.size(); ++k) {
    ctx->End(stamps[base + 2 * k].get());
    dispatch(step_sequence[k]);
    ctx->End(stamps[base + 2 * k + 1].get());
  }
  ctx->End(disjoint.get());
  const auto dj = wait_for<D3D11_QUERY_DATA_TIMESTAMP_DISJOINT>(disjoint.get(), "timestamp disjoint");
  if (dj.Disjoint || dj.Frequency == 0) return;
  std::vector<bool> seen(n_step_passes, false);
  for (std::size_t k = 0; k < step_sequence.size(); ++k) {
    const auto a = wait_for<UINT64>(stamps[base + 2 * k].get(), "timestamp");
    const auto b = wait_for<UINT64>(stamps[base + 2 * k + 1].get(), "timestamp");
    PassTiming& t = timings[step_sequence[k]];
    t.total_ms += static_cast<double>(b - a) * 1e3 / static_cast<double>(dj.Frequency);
    if (!seen[step_sequence[k]]) t.runs += 1, seen[step_sequence[k]] = true;
  }
}

// The timestamps of queries [2 begin, 2 end) added to timings[t0 + ...]; a disjoint interval
// (the GPU's clock changed, e.g. power management) is skipped.
void D3D11Backend::Impl::collect_timings(std::size_t begin, std::size_t end, std::size_t t0) {
  const auto dj = wait_for<D3D11_QUERY_DATA_TIMESTAMP_DISJOINT>(disjoint.get(), "timestamp disjoint");
  if (dj.Disjoint || dj.Frequency == 0) return;
  if (t0 == SIZE_MAX) t0 = begin;
  for (std::size_t i = begin; i < end; ++i) {
    const auto a = wait_for<UINT64>(stamps[2 * i].get(), "timestamp");
    const auto b = wait_for<UINT64>(stamps[2 * i + 1].get(), "timestamp");
    PassTiming& t = timings[t0 + (i - begin)];
    t.total_ms += static_cast<double>(b - a) * 1e3 / static_cast<double>(dj.Frequency);
    t.runs += 1;
  }
}

std::vector<std::string> D3D11Backend::Impl::debug_messages() const {
  std::vector<std::string> out;
  if (!info_queue) return out;
  const UINT64 n = info_queue->GetNumStoredMessages();
  for (UINT64 i = 0; i < n; ++i) {
    SIZE_T len = 0;
    if (FAILED(info_queue->GetMessage(i, nullptr, &len)) || len == 0) continue;
    std::vector<std::byte> raw(len);
    auto* m = reinterpret_cast<D3D11_MESSAGE*>(raw.data());
    if (FAILED(info_queue->GetMessage(i, m, &len))) continue;
    static const char* const kSeverity[] = {"corruption", "error", "warning", "info", "message"};
    const auto s = static_cast<std::size_t>(m->Severity);
    out.push_back(std::string(s < 5 ? kSeverity[s] : "?") + ": " +
                  std::string(m->pDescription, m->DescriptionByteLength ? m->DescriptionByteLength - 1 : 0));
  }
  return out;
}

D3D11Backend::D3D11Backend(Plan plan, const D3D11Options& options)
    : GpuBackend(std::move(plan)),
      impl_(
          std::make_unique<Impl>(GpuBackend::plan(), mesh_capacity(), lowered(), timings(), n_step_passes(), options)) {
  set_state(State{});
}
D3D11Backend::~D3D11Backend() = default;

std::string D3D11Backend::device_name() const {
  return impl_->adapter_name + " (" + (impl_->options.warp ? "WARP, " : "") + "Direct3D 11, feature level " +
         level_name(impl_->level) + ")";
}

// ---- the device interface (gpu_backend.h) ----

void D3D11Backend::upload(ResourceId id, const std::vector<std::byte>& bytes, std::uint64_t offset) {
  impl_->upload(id, bytes, offset);
}

std::vector<std::byte> D3D11Backend::download(ResourceId id, std::optional<std::uint64_t> limit) {
  return impl_->download(id, limit);
}

void D3D11Backend::run(std::size_t begin, std::size_t end) { impl_->run(begin, end); }
void D3D11Backend::run_step() { impl_->run_step(); }
void D3D11Backend::resize(ResourceId id, std::uint64_t count) { impl_->resize_buffer(id, count); }

SurfaceMesh D3D11Backend::surface_geometry_shader() { return impl_->surface_geometry_shader(); }

bool D3D11Backend::adopted_device() const { return impl_->options.host_device != nullptr; }

Backend::DeviceBuffers D3D11Backend::surface_on_device() {
  const gpu::SurfaceCounts counts = run_surface("surface_on_device");
  DeviceBuffers out = particles_on_device();
  out.vertices =
      reinterpret_cast<std::uint64_t>(impl_->buffers[static_cast<std::size_t>(ResourceId::Vertices)].srv.get());
  out.indices =
      reinterpret_cast<std::uint64_t>(impl_->buffers[static_cast<std::size_t>(ResourceId::Indices)].srv.get());
  out.vertex_count = counts.n_vertices;
  out.index_count = 3u * counts.n_triangles;
  impl_->copy_args();  // the arguments buffer (DRAWINDIRECT_ARGS) gets the generate pass's counts
  out.draw_args = reinterpret_cast<std::uint64_t>(impl_->args.get());
  out.draw_args_offset = offsetof(gpu::SurfaceCounts, draw_indexed);
  return out;
}

Backend::DeviceBuffers D3D11Backend::particles_on_device() {
  DeviceBuffers out;
  out.particles =
      reinterpret_cast<std::uint64_t>(impl_->buffers[static_cast<std::size_t>(ResourceId::Particles)].srv.get());
  out.particle_count = n_active();
  return out;
}

std::vector<std::string> D3D11Backend::debug_messages() const { return impl_->debug_messages(); }

}  // namespace fluid
