// d3d11_backend.cpp - lowering of a Plan to Direct3D 11 compute.
//
// Resources come from the plan's resource list (structured and constant buffers; the terrain's
// maps as 2D textures and their sampler), shaders and their bindings from its pass list; nothing
// here knows the method. Per pass: a timestamp, the shader with its views bound at the plan's
// registers (Binding::reg: Access::Read -> SRV t<reg>, ReadWrite -> UAV u<reg>, the pass's UAVs
// numbered from u0, Uniform -> b0, Sampled -> a texture's SRV t<reg> or a sampler s<reg>), the dispatch, every
// view unbound again (so that no buffer is ever bound as SRV and UAV at once), a timestamp.
// D3D11 orders dependent dispatches itself: no barriers.
#include "fluid/d3d11_backend.h"

#include "d3d11_check.h"
#include "d3d11_shaders.h"
#include "fluid/layout.h"

#include <d3d11_1.h>
#include <d3d11sdklayers.h>
#include <dxgi1_2.h>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <set>
#include <thread>
#include <utility>

namespace fluid {

namespace {

// A minimal owning COM pointer (no WRL/ATL: the same code for MSVC and mingw-w64).
template <class T>
class Com {
 public:
  Com() = default;
  Com(const Com&) = delete;
  Com& operator=(const Com&) = delete;
  Com(Com&& o) noexcept : p_(std::exchange(o.p_, nullptr)) {}
  Com& operator=(Com&& o) noexcept {
    if (this != &o) reset(std::exchange(o.p_, nullptr));
    return *this;
  }
  ~Com() { reset(); }
  void reset(T* p = nullptr) {
    if (p_) p_->Release();
    p_ = p;
  }
  T* get() const { return p_; }
  T* operator->() const { return p_; }
  T** put() {
    reset();
    return &p_;
  }
  explicit operator bool() const { return p_ != nullptr; }

 private:
  T* p_ = nullptr;
};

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

// D3D11 limits a structured buffer's stride to 2048 bytes: a larger element (the 16 KiB
// marching-cubes table) is made an array of 4-byte words, StructuredBuffer<int> in HLSL.
constexpr std::uint32_t kMaxStride = 2048;
std::uint32_t stride_of(const BufferDesc& d) { return d.element_size <= kMaxStride ? d.element_size : 4u; }

// The plan's register limits (plan.h, assign_registers) are Direct3D 11's at feature level 11_0.
static_assert(kMaxUavRegisters == D3D11_PS_CS_UAV_REGISTER_COUNT);
static_assert(kMaxSrvRegisters == D3D11_COMMONSHADER_INPUT_RESOURCE_SLOT_COUNT);
static_assert(kMaxSamplerRegisters == D3D11_COMMONSHADER_SAMPLER_SLOT_COUNT);

// One resource of the plan: a buffer (with its SRV and UAV, or a constant buffer alone), a
// texture with its SRV, or a sampler.
struct Buffer {
  Com<ID3D11Buffer> buffer;
  Com<ID3D11Texture2D> texture;
  Com<ID3D11SamplerState> sampler;
  Com<ID3D11ShaderResourceView> srv;
  Com<ID3D11UnorderedAccessView> uav;
  // A ResourceKind::Typed buffer's views, by TexelFormat (those whose texels its elements hold).
  std::array<Com<ID3D11ShaderResourceView>, kTexelFormatCount> typed_srv;
  std::array<Com<ID3D11UnorderedAccessView>, kTexelFormatCount> typed_uav;
  std::uint64_t bytes = 0;
};

DXGI_FORMAT dxgi_format(TexelFormat f) {
  switch (f) {
    case TexelFormat::R32Float: return DXGI_FORMAT_R32_FLOAT;
    case TexelFormat::R32G32B32A32Float: return DXGI_FORMAT_R32G32B32A32_FLOAT;
    case TexelFormat::R32Uint: return DXGI_FORMAT_R32_UINT;
    case TexelFormat::R32G32B32A32Uint: return DXGI_FORMAT_R32G32B32A32_UINT;
    case TexelFormat::None: break;
  }
  throw std::logic_error("a texture without a texel format");
}

}  // namespace

struct D3D11Backend::Impl {
  // The GpuBackend's plan, lowered passes and timings (gpu_backend.h), which this device lowers.
  Plan& plan;
  const std::vector<PassDesc>& lowered;
  std::vector<PassTiming>& timings;  // and the geometry-shader draw's last, with a surface
  const std::size_t n_step_passes;
  D3D11Options options;

  Com<ID3D11Device> device;
  Com<ID3D11DeviceContext> ctx;
  Com<ID3D11InfoQueue> info_queue;
  D3D_FEATURE_LEVEL level{};
  std::string adapter_name;

  std::array<Buffer, kBufferIdCount> buffers{};
  Com<ID3D11Buffer> args;     // copy of SurfCounts, readable as indirect arguments
  Com<ID3D11Buffer> staging;  // CPU-readable, as large as the largest readback
  std::uint64_t staging_bytes = 0;

  std::vector<Com<ID3D11ComputeShader>> shaders;  // one per lowered pass

  Com<ID3D11Query> disjoint;
  std::vector<Com<ID3D11Query>> stamps;  // 2 per lowered pass, then 2 for the geometry-shader draw

  // The geometry-shader route (Plan::surface_geometry).
  Com<ID3D11VertexShader> points_vs;
  Com<ID3D11GeometryShader> surface_gs;
  Com<ID3D11Query> so_stats;
  Com<ID3D11Buffer> so_buffer;  // captured SurfaceVertex, 3 per triangle
  std::uint64_t so_vertices = 0;

  static constexpr double kTimeoutS = 120.0;  // a query not answered by then is an error, not a hang

  // (The registers are the binding lists', within feature level 11_0's: GpuBackend sets them.)
  Impl(Plan& p, const std::vector<PassDesc>& passes, std::vector<PassTiming>& t, std::size_t n_step,
       const D3D11Options& o)
      : plan(p), lowered(passes), timings(t), n_step_passes(n_step), options(o) {
    if (plan.has_surface()) timings.push_back({plan.surface_geometry.name, 0.0, 0});
    create_device();
    check_capacity();
    create_buffers();
    create_shaders();
    create_queries();
  }

  // ---- device -----------------------------------------------------------------------------------

  // The host's device (D3D11Options::host_device), referenced, not made.
  void adopt_device() {
    if (options.warp || options.adapter_index >= 0)
      throw std::invalid_argument(
          "D3D11: a host device (D3D11Options::host_device) is not to be combined with WARP or "
          "an adapter index");
    options.host_device->AddRef();
    device.reset(options.host_device);
    if (options.host_context) {
      Com<ID3D11Device> owner;
      options.host_context->GetDevice(owner.put());
      if (owner.get() != device.get())
        throw std::invalid_argument("D3D11: host_context is not a context of host_device");
      if (options.host_context->GetType() != D3D11_DEVICE_CONTEXT_IMMEDIATE)
        throw std::invalid_argument("D3D11: host_context must be the device's immediate context, not a deferred one");
      options.host_context->AddRef();
      ctx.reset(options.host_context);
    } else {
      device->GetImmediateContext(ctx.put());
    }
    level = device->GetFeatureLevel();
  }

  void create_device() {
    if (options.host_device) {
      adopt_device();
    } else {
      make_device();
    }
    describe_device();
  }

  void make_device() {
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
    const HRESULT hr = D3D11CreateDevice(adapter.get(), type, nullptr, flags, levels, 3, D3D11_SDK_VERSION,
                                         device.put(), &level, ctx.put());
    if (hr == DXGI_ERROR_SDK_COMPONENT_MISSING && options.debug_layer)
      throw NoD3D11DeviceError("D3D11CreateDevice with the debug layer failed: " + d3d::hresult_text(hr) +
                               "; the layer comes with the Windows optional feature 'Graphics Tools'");
    if (FAILED(hr))
      throw NoD3D11DeviceError("no Direct3D 11 device: D3D11CreateDevice on " + which + " failed: " +
                               d3d::hresult_text(hr) + (options.warp ? "" : " (try the WARP software device)"));
  }

  void describe_device() {
    Com<IDXGIDevice> dxgi;
    D3D_CHECK(device->QueryInterface(__uuidof(IDXGIDevice), reinterpret_cast<void**>(dxgi.put())));
    Com<IDXGIAdapter> a;
    D3D_CHECK(dxgi->GetAdapter(a.put()));
    DXGI_ADAPTER_DESC ad{};
    D3D_CHECK(a->GetDesc(&ad));
    adapter_name = utf8(ad.Description);
    if (level < D3D_FEATURE_LEVEL_11_0)
      throw NoD3D11DeviceError("the Direct3D 11 device '" + adapter_name + "' offers feature level " +
                               level_name(level) +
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
  void check_capacity() const {
    for (const auto& pass : lowered) {
      const std::uint64_t groups = plan.groups(pass);
      if (groups > D3D11_CS_DISPATCH_MAX_THREAD_GROUPS_PER_DIMENSION)
        throw D3D11Error("scene too large for Direct3D 11: pass '" + pass.name + "' needs " + std::to_string(groups) +
                         " thread groups, at most " +
                         std::to_string(D3D11_CS_DISPATCH_MAX_THREAD_GROUPS_PER_DIMENSION) +
                         " are allowed (fewer particles or a coarser grid)");
    }
    for (const auto& b : plan.buffers) {
      if (b.is_buffer() && (b.element_size % 4 != 0 || b.bytes() > 0xffffffffull))
        throw D3D11Error("buffer '" + b.name + "' (" + std::to_string(b.count) + " x " +
                         std::to_string(b.element_size) +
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

  std::string call(const char* what, const std::string& name) const { return std::string(what) + " (" + name + ")"; }
  void check(HRESULT hr, const std::string& what) const { d3d::check(hr, what.c_str(), device.get()); }

  // ---- buffers ----------------------------------------------------------------------------------

  // A resource's creation checked; out of memory is the scene being too large for the device.
  void check_created(HRESULT hr, std::uint64_t bytes, const char* what, const std::string& name, const char* fn) const {
    if (hr == E_OUTOFMEMORY)
      throw D3D11Error("scene too large for the device '" + adapter_name + "': allocating " + std::to_string(bytes) +
                       " bytes for " + what + " '" + name + "' failed with " + d3d::hresult_text(hr));
    check(hr, call(fn, name));
  }

  // A texture: default usage (set_state writes its texels), an SRV over its one mip level.
  Buffer make_texture(const BufferDesc& d) {
    Buffer b;
    b.bytes = d.bytes();
    D3D11_TEXTURE2D_DESC td{};
    td.Width = d.width;
    td.Height = d.height;
    td.MipLevels = 1;
    td.ArraySize = 1;
    td.Format = dxgi_format(d.format);
    td.SampleDesc.Count = 1;
    td.Usage = D3D11_USAGE_DEFAULT;
    td.BindFlags = D3D11_BIND_SHADER_RESOURCE;
    check_created(device->CreateTexture2D(&td, nullptr, b.texture.put()), b.bytes, "texture", d.name,
                  "ID3D11Device::CreateTexture2D");
    D3D11_SHADER_RESOURCE_VIEW_DESC sd{};
    sd.Format = td.Format;
    sd.ViewDimension = D3D11_SRV_DIMENSION_TEXTURE2D;
    sd.Texture2D.MostDetailedMip = 0;
    sd.Texture2D.MipLevels = 1;
    check(device->CreateShaderResourceView(b.texture.get(), &sd, b.srv.put()),
          call("ID3D11Device::CreateShaderResourceView", d.name));
    return b;
  }

  // ResourceKind::Sampler: point filtering, clamp-to-edge, LOD 0 only.
  Buffer make_sampler(const BufferDesc& d) {
    Buffer b;
    D3D11_SAMPLER_DESC sd{};
    sd.Filter = D3D11_FILTER_MIN_MAG_MIP_POINT;
    sd.AddressU = D3D11_TEXTURE_ADDRESS_CLAMP;
    sd.AddressV = D3D11_TEXTURE_ADDRESS_CLAMP;
    sd.AddressW = D3D11_TEXTURE_ADDRESS_CLAMP;
    sd.MipLODBias = 0.0f;
    sd.MaxAnisotropy = 1;
    sd.ComparisonFunc = D3D11_COMPARISON_NEVER;
    sd.MinLOD = 0.0f;
    sd.MaxLOD = 0.0f;
    check(device->CreateSamplerState(&sd, b.sampler.put()), call("ID3D11Device::CreateSamplerState", d.name));
    return b;
  }

  Buffer make_buffer(const BufferDesc& d) {
    Buffer b;
    if (d.kind == ResourceKind::Texture2D) return make_texture(d);
    if (d.kind == ResourceKind::Sampler) return make_sampler(d);
    if (d.kind == ResourceKind::Uniform) {
      b.bytes = (std::max<std::uint64_t>(d.bytes(), 16) + 15) / 16 * 16;
      D3D11_BUFFER_DESC bd{};
      bd.ByteWidth = static_cast<UINT>(b.bytes);
      bd.Usage = D3D11_USAGE_DEFAULT;
      bd.BindFlags = D3D11_BIND_CONSTANT_BUFFER;
      check(device->CreateBuffer(&bd, nullptr, b.buffer.put()), call("ID3D11Device::CreateBuffer", d.name));
      return b;
    }
    if (d.kind == ResourceKind::Typed) return make_typed(d);
    const std::uint32_t stride = stride_of(d);
    const std::uint64_t elements = std::max<std::uint64_t>(d.bytes() / stride, 1);
    b.bytes = elements * stride;
    D3D11_BUFFER_DESC bd{};
    bd.ByteWidth = static_cast<UINT>(b.bytes);
    bd.Usage = D3D11_USAGE_DEFAULT;
    bd.BindFlags = D3D11_BIND_SHADER_RESOURCE | D3D11_BIND_UNORDERED_ACCESS;
    bd.MiscFlags = D3D11_RESOURCE_MISC_BUFFER_STRUCTURED;
    bd.StructureByteStride = stride;
    check_created(device->CreateBuffer(&bd, nullptr, b.buffer.put()), b.bytes, "buffer", d.name,
                  "ID3D11Device::CreateBuffer");
    D3D11_SHADER_RESOURCE_VIEW_DESC sd{};
    sd.Format = DXGI_FORMAT_UNKNOWN;
    sd.ViewDimension = D3D11_SRV_DIMENSION_BUFFER;
    sd.Buffer.FirstElement = 0;
    sd.Buffer.NumElements = static_cast<UINT>(elements);
    check(device->CreateShaderResourceView(b.buffer.get(), &sd, b.srv.put()),
          call("ID3D11Device::CreateShaderResourceView", d.name));
    D3D11_UNORDERED_ACCESS_VIEW_DESC ud{};
    ud.Format = DXGI_FORMAT_UNKNOWN;
    ud.ViewDimension = D3D11_UAV_DIMENSION_BUFFER;
    ud.Buffer.FirstElement = 0;
    ud.Buffer.NumElements = static_cast<UINT>(elements);
    check(device->CreateUnorderedAccessView(b.buffer.get(), &ud, b.uav.put()),
          call("ID3D11Device::CreateUnorderedAccessView", d.name));
    return b;
  }

  // A typed buffer: no structure (a structured buffer has no typed views), its typed SRV and UAV
  // in its format and in each its passes view it in (Buffer<T> read, RWBuffer<T> written).
  Buffer make_typed(const BufferDesc& d) {
    Buffer b;
    b.bytes = (std::max<std::uint64_t>(d.bytes(), 16) + 15) / 16 * 16;
    D3D11_BUFFER_DESC bd{};
    bd.ByteWidth = static_cast<UINT>(b.bytes);
    bd.Usage = D3D11_USAGE_DEFAULT;
    bd.BindFlags = D3D11_BIND_SHADER_RESOURCE | D3D11_BIND_UNORDERED_ACCESS;
    check_created(device->CreateBuffer(&bd, nullptr, b.buffer.put()), b.bytes, "buffer", d.name,
                  "ID3D11Device::CreateBuffer");
    std::set<TexelFormat> formats{d.format};  // its own, and those its bindings view it in
    for (const auto& pass : lowered)
      for (const Binding& x : pass.bindings)
        if (x.buffer == d.id) formats.insert(view_format(x, d));
    for (const TexelFormat f : formats) {
      const UINT texels = static_cast<UINT>(b.bytes / texel_bytes(f));
      D3D11_SHADER_RESOURCE_VIEW_DESC sd{};
      sd.Format = dxgi_format(f);
      sd.ViewDimension = D3D11_SRV_DIMENSION_BUFFER;
      sd.Buffer.FirstElement = 0;
      sd.Buffer.NumElements = texels;
      const auto i = static_cast<std::size_t>(f);
      check(device->CreateShaderResourceView(b.buffer.get(), &sd, b.typed_srv[i].put()),
            call("ID3D11Device::CreateShaderResourceView", d.name + " as " + format_name(f)));
      D3D11_UNORDERED_ACCESS_VIEW_DESC ud{};
      ud.Format = dxgi_format(f);
      ud.ViewDimension = D3D11_UAV_DIMENSION_BUFFER;
      ud.Buffer.FirstElement = 0;
      ud.Buffer.NumElements = texels;
      check(device->CreateUnorderedAccessView(b.buffer.get(), &ud, b.typed_uav[i].put()),
            call("ID3D11Device::CreateUnorderedAccessView", d.name + " as " + format_name(f)));
    }
    return b;
  }

  Buffer& buf(BufferId id) { return buffers[static_cast<std::size_t>(id)]; }

  BufferDesc& desc(BufferId id) {
    for (auto& b : plan.buffers)
      if (b.id == id) return b;
    throw std::logic_error("plan has no such buffer");
  }

  void create_buffers() {
    for (const auto& d : plan.buffers) {
      buf(d.id) = make_buffer(d);
      if (d.indirect) {
        // D3D11 cannot make a structured buffer DRAWINDIRECT_ARGS: the shaders write the
        // structured one, and it is copied here before each indirect dispatch or draw.
        D3D11_BUFFER_DESC bd{};
        bd.ByteWidth = static_cast<UINT>(buf(d.id).bytes);
        bd.Usage = D3D11_USAGE_DEFAULT;
        bd.MiscFlags = D3D11_RESOURCE_MISC_DRAWINDIRECT_ARGS;
        check(device->CreateBuffer(&bd, nullptr, args.put()),
              call("ID3D11Device::CreateBuffer", d.name + " arguments"));
      }
    }
  }

  // A buffer made larger (its contents are lost); the passes look their views up when bound.
  void resize_buffer(BufferId id, std::uint64_t count) {
    BufferDesc& d = desc(id);
    d.count = count;
    buf(id) = make_buffer(d);
  }

  void ensure_staging(std::uint64_t bytes) {
    if (bytes <= staging_bytes) return;
    D3D11_BUFFER_DESC bd{};
    bd.ByteWidth = static_cast<UINT>(bytes);
    bd.Usage = D3D11_USAGE_STAGING;
    bd.CPUAccessFlags = D3D11_CPU_ACCESS_READ;
    check(device->CreateBuffer(&bd, nullptr, staging.put()), "ID3D11Device::CreateBuffer (staging)");
    staging_bytes = bytes;
  }

  // ---- shaders ----------------------------------------------------------------------------------

  void create_shaders() {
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

  void create_queries() {
    D3D11_QUERY_DESC qd{D3D11_QUERY_TIMESTAMP_DISJOINT, 0};
    check(device->CreateQuery(&qd, disjoint.put()), "ID3D11Device::CreateQuery (timestamp disjoint)");
    qd.Query = D3D11_QUERY_TIMESTAMP;
    stamps.resize(2 * (lowered.size() + 1));
    for (auto& q : stamps) check(device->CreateQuery(&qd, q.put()), "ID3D11Device::CreateQuery (timestamp)");
  }

  // ---- passes -----------------------------------------------------------------------------------

  // SurfCounts -> the indirect-arguments buffer (it was written by a pass as a structured UAV).
  void copy_args() {
    const D3D11_BOX box{0, 0, 0, static_cast<UINT>(sizeof(gpu::SurfaceCounts)), 1, 1};
    ctx->CopySubresourceRegion(args.get(), 0, 0, 0, 0, buf(BufferId::SurfCounts).buffer.get(), 0, &box);
  }

  // One binding of a compute pass at its register (Binding::reg), or (bound = false) that register
  // cleared: the constant buffer b<reg>, the UAV u<reg>, the sampler s<reg>, or the SRV t<reg> of
  // a buffer read or a texture sampled.
  bool typed(const Binding& b) const { return plan.buffer(b.buffer).kind == ResourceKind::Typed; }
  std::size_t view(const Binding& b) const { return static_cast<std::size_t>(view_format(b, plan.buffer(b.buffer))); }

  void bind_cs(const Binding& b, bool bound) {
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

  void dispatch(std::size_t i) {
    const PassDesc& pass = lowered[i];
    if (pass.domain == Domain::MarkedBricks) copy_args();  // before SurfCounts may be bound
    ctx->CSSetShader(shaders[i].get(), nullptr, 0);
    for (const Binding& b : pass.bindings) bind_cs(b, true);
    if (pass.domain == Domain::MarkedBricks) ctx->DispatchIndirect(args.get(), offsetof(gpu::SurfaceCounts, dispatch));
    else ctx->Dispatch(plan.groups(pass), 1, 1);
    // Unbound at once: the next pass may bind any of these buffers the other way.
    for (const Binding& b : pass.bindings) bind_cs(b, false);
    ctx->CSSetShader(nullptr, nullptr, 0);
  }

  // Lowered passes [begin, end), each between two timestamps, all inside one disjoint query.
  void run(std::size_t begin, std::size_t end) {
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

  // Waits for a query's answer (GetData returns S_FALSE until the GPU has reached it).
  template <class T>
  T wait_for(ID3D11Query* q, const char* what) {
    T data{};
    const auto start = std::chrono::steady_clock::now();
    for (;;) {
      const HRESULT hr = ctx->GetData(q, &data, sizeof data, 0);
      if (hr == S_OK) return data;
      check(hr, std::string("ID3D11DeviceContext::GetData (") + what + ")");
      if (std::chrono::steady_clock::now() - start > std::chrono::duration<double>(kTimeoutS))
        throw D3D11Error("the GPU did not answer a " + std::string(what) + " query within " +
                         std::to_string(kTimeoutS) + " s (device '" + adapter_name + "')");
      std::this_thread::yield();
    }
  }

  // The timestamps of queries [2 begin, 2 end) added to timings[t0 + ...]; a disjoint interval
  // (the GPU's clock changed, e.g. power management) is skipped.
  void collect_timings(std::size_t begin, std::size_t end, std::size_t t0 = SIZE_MAX) {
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

  // ---- transfers --------------------------------------------------------------------------------

  void upload(BufferId id, const std::vector<std::byte>& bytes, std::uint64_t offset = 0) {
    if (bytes.empty()) return;  // also a sampler: nothing to upload
    Buffer& b = buf(id);
    const BufferDesc& d = plan.buffer(id);
    if (d.kind == ResourceKind::Texture2D) {
      // The whole texture, rows tightly packed (texel (x, y) at x + width y).
      if (offset != 0 || bytes.size() != d.bytes()) throw std::logic_error("partial upload to the texture " + d.name);
      const UINT row = d.width * d.element_size;
      ctx->UpdateSubresource(b.texture.get(), 0, nullptr, bytes.data(), row, row * d.height);
      return;
    }
    if (d.kind == ResourceKind::Uniform) {
      // A constant buffer is updated whole.
      std::vector<std::byte> whole(b.bytes);
      std::memcpy(whole.data(), bytes.data(), std::min<std::size_t>(bytes.size(), whole.size()));
      ctx->UpdateSubresource(b.buffer.get(), 0, nullptr, whole.data(), 0, 0);
      return;
    }
    if (offset + bytes.size() > b.bytes) throw std::logic_error("upload beyond the buffer " + plan.buffer(id).name);
    const D3D11_BOX box{static_cast<UINT>(offset), 0, 0, static_cast<UINT>(offset + bytes.size()), 1, 1};
    ctx->UpdateSubresource(b.buffer.get(), 0, &box, bytes.data(), 0, 0);
  }

  // A texture's texels, rows tightly packed, through a staging texture of its own.
  std::vector<std::byte> download_texture(const BufferDesc& d) {
    D3D11_TEXTURE2D_DESC td{};
    buf(d.id).texture->GetDesc(&td);
    td.Usage = D3D11_USAGE_STAGING;
    td.BindFlags = 0;
    td.CPUAccessFlags = D3D11_CPU_ACCESS_READ;
    Com<ID3D11Texture2D> stage;
    check(device->CreateTexture2D(&td, nullptr, stage.put()), call("ID3D11Device::CreateTexture2D (staging)", d.name));
    ctx->CopyResource(stage.get(), buf(d.id).texture.get());
    D3D11_MAPPED_SUBRESOURCE m{};
    check(ctx->Map(stage.get(), 0, D3D11_MAP_READ, 0, &m), call("ID3D11DeviceContext::Map", d.name));
    std::vector<std::byte> out(d.bytes());
    const std::size_t row = std::size_t{d.width} * d.element_size;
    for (std::uint32_t y = 0; y < d.height; ++y)
      std::memcpy(out.data() + y * row, static_cast<const std::byte*>(m.pData) + std::size_t{y} * m.RowPitch, row);
    ctx->Unmap(stage.get(), 0);
    return out;
  }

  std::vector<std::byte> download(BufferId id, std::optional<std::uint64_t> limit = std::nullopt) {
    const std::uint64_t size = std::min(limit.value_or(plan.buffer(id).bytes()), plan.buffer(id).bytes());
    std::vector<std::byte> out(size);
    if (size == 0) return out;  // also a sampler: no contents
    if (plan.buffer(id).kind == ResourceKind::Texture2D) {
      out = download_texture(plan.buffer(id));
      out.resize(size);
      return out;
    }
    ensure_staging(size);
    const D3D11_BOX box{0, 0, 0, static_cast<UINT>(size), 1, 1};
    ctx->CopySubresourceRegion(staging.get(), 0, 0, 0, 0, buf(id).buffer.get(), 0, &box);
    D3D11_MAPPED_SUBRESOURCE m{};
    check(ctx->Map(staging.get(), 0, D3D11_MAP_READ, 0, &m), call("ID3D11DeviceContext::Map", plan.buffer(id).name));
    std::memcpy(out.data(), m.pData, size);
    ctx->Unmap(staging.get(), 0);
    return out;
  }

  // ---- the geometry-shader route ----------------------------------------------------------------

  void grow_so(std::uint64_t vertices) {
    const std::uint64_t bytes = std::max<std::uint64_t>(vertices, 3) * sizeof(gpu::SurfaceVertex);
    if (bytes > 0xffffffffull) throw D3D11Error("the geometry-shader surface needs more than 4 GiB of stream output");
    D3D11_BUFFER_DESC bd{};
    bd.ByteWidth = static_cast<UINT>(bytes);
    bd.Usage = D3D11_USAGE_DEFAULT;
    bd.BindFlags = D3D11_BIND_STREAM_OUTPUT;
    check(device->CreateBuffer(&bd, nullptr, so_buffer.put()), "ID3D11Device::CreateBuffer (stream output)");
    so_vertices = bytes / sizeof(gpu::SurfaceVertex);
  }

  // Points (one per corner of the marked bricks, SurfaceCounts::draw) through the geometry
  // shader; its triangles streamed out, nothing rasterised.
  void draw_geometry() {
    const PassDesc& pass = plan.surface_geometry;
    const std::size_t q = 2 * lowered.size();
    copy_args();
    ctx->Begin(disjoint.get());
    ctx->End(stamps[q].get());
    ctx->IASetInputLayout(nullptr);
    ctx->IASetPrimitiveTopology(D3D11_PRIMITIVE_TOPOLOGY_POINTLIST);
    ctx->VSSetShader(points_vs.get(), nullptr, 0);
    ctx->GSSetShader(surface_gs.get(), nullptr, 0);
    ctx->PSSetShader(nullptr, nullptr, 0);
    for (const Binding& b : pass.bindings) {
      Buffer& r = buf(b.buffer);
      if (b.access == Access::Uniform) {
        ID3D11Buffer* cb = r.buffer.get();
        ctx->GSSetConstantBuffers(b.reg, 1, &cb);
      } else {
        ID3D11ShaderResourceView* v = typed(b) ? r.typed_srv.at(view(b)).get() : r.srv.get();
        ctx->GSSetShaderResources(b.reg, 1, &v);
      }
    }
    ID3D11Buffer* target = so_buffer.get();
    const UINT offset = 0;
    ctx->SOSetTargets(1, &target, &offset);
    ctx->Begin(so_stats.get());
    ctx->DrawInstancedIndirect(args.get(), offsetof(gpu::SurfaceCounts, draw));
    ctx->End(so_stats.get());
    ID3D11Buffer* none = nullptr;
    ctx->SOSetTargets(1, &none, &offset);
    ID3D11Buffer* no_cb = nullptr;
    ID3D11ShaderResourceView* no_srv = nullptr;
    for (const Binding& b : pass.bindings) {
      if (b.access == Access::Uniform) ctx->GSSetConstantBuffers(b.reg, 1, &no_cb);
      else ctx->GSSetShaderResources(b.reg, 1, &no_srv);
    }
    ctx->VSSetShader(nullptr, nullptr, 0);
    ctx->GSSetShader(nullptr, nullptr, 0);
    ctx->End(stamps[q + 1].get());
    ctx->End(disjoint.get());
    collect_timings(lowered.size(), lowered.size() + 1, timings.size() - 1);
  }

  SurfaceMesh surface_geometry_shader() {
    if (plan.surface_passes.empty())
      throw std::logic_error(
          "surface_geometry_shader: the plan has no surface passes (build it with PlanOptions::surface)");
    std::size_t field_end = n_step_passes;
    while (lowered[field_end].shader != ShaderId::SurfaceField) ++field_end;
    ++field_end;
    if (so_vertices == 0) grow_so(3ull * plan.params.surface.triangle_capacity);
    D3D11_QUERY_DATA_SO_STATISTICS prims{};
    for (int attempt = 0; attempt < 2; ++attempt) {
      run(n_step_passes, field_end);
      draw_geometry();
      prims = wait_for<D3D11_QUERY_DATA_SO_STATISTICS>(so_stats.get(), "stream-output statistics");
      if (prims.PrimitivesStorageNeeded <= prims.NumPrimitivesWritten) break;
      grow_so(3 * (prims.PrimitivesStorageNeeded + prims.PrimitivesStorageNeeded / 4));  // draw again
    }
    const std::uint64_t n = prims.NumPrimitivesWritten;
    std::vector<std::byte> bytes(n * 3 * sizeof(gpu::SurfaceVertex));
    if (!bytes.empty()) {
      ensure_staging(bytes.size());
      const D3D11_BOX box{0, 0, 0, static_cast<UINT>(bytes.size()), 1, 1};
      ctx->CopySubresourceRegion(staging.get(), 0, 0, 0, 0, so_buffer.get(), 0, &box);
      D3D11_MAPPED_SUBRESOURCE m{};
      check(ctx->Map(staging.get(), 0, D3D11_MAP_READ, 0, &m), "ID3D11DeviceContext::Map (stream output)");
      std::memcpy(bytes.data(), m.pData, bytes.size());
      ctx->Unmap(staging.get(), 0);
    }
    return unpack_surface_soup(bytes);
  }

  std::vector<std::string> debug_messages() const {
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
};

D3D11Backend::D3D11Backend(Plan plan, const D3D11Options& options)
    : GpuBackend(std::move(plan)),
      impl_(std::make_unique<Impl>(plan_mut(), lowered(), timings(), n_step_passes(), options)) {
  set_state(State{});
}
D3D11Backend::~D3D11Backend() = default;

std::string D3D11Backend::device_name() const {
  return impl_->adapter_name + " (" + (impl_->options.warp ? "WARP, " : "") + "Direct3D 11, feature level " +
         level_name(impl_->level) + ")";
}

// ---- the device interface (gpu_backend.h) ----

void D3D11Backend::upload(BufferId id, const std::vector<std::byte>& bytes, std::uint64_t offset) {
  impl_->upload(id, bytes, offset);
}

std::vector<std::byte> D3D11Backend::download(BufferId id, std::optional<std::uint64_t> limit) {
  return impl_->download(id, limit);
}

void D3D11Backend::run(std::size_t begin, std::size_t end) { impl_->run(begin, end); }
void D3D11Backend::resize(BufferId id, std::uint64_t count) { impl_->resize_buffer(id, count); }

SurfaceMesh D3D11Backend::surface_geometry_shader() { return impl_->surface_geometry_shader(); }

bool D3D11Backend::adopted_device() const { return impl_->options.host_device != nullptr; }

Backend::DeviceBuffers D3D11Backend::surface_on_device() {
  const gpu::SurfaceCounts counts = run_surface("surface_on_device");
  DeviceBuffers out = particles_on_device();
  out.vertices =
      reinterpret_cast<std::uint64_t>(impl_->buffers[static_cast<std::size_t>(BufferId::Vertices)].srv.get());
  out.indices = reinterpret_cast<std::uint64_t>(impl_->buffers[static_cast<std::size_t>(BufferId::Indices)].srv.get());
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
      reinterpret_cast<std::uint64_t>(impl_->buffers[static_cast<std::size_t>(BufferId::Particles)].srv.get());
  out.particle_count = n_active();
  return out;
}

std::vector<std::string> D3D11Backend::debug_messages() const { return impl_->debug_messages(); }

}  // namespace fluid
