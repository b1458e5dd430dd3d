// d3d11_backend_impl.h - the Direct3D 11 backend's device state (D3D11Backend::Impl), shared by
// its sources: d3d11_backend.cpp (the device, the shaders and their check against their passes,
// the passes' dispatch and timings, the backend's interface), d3d11_resources.cpp (buffers,
// textures, samplers and transfers) and d3d11_geometry.cpp (the geometry-shader route: stream
// output).
#pragma once

#include "fluid/d3d11_backend.h"

#include "d3d11_check.h"
#include "d3d11_shaders.h"
#include "fluid/layout.h"

#include <d3d11_1.h>
#include <d3d11sdklayers.h>
#include <dxgi1_2.h>

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace fluid {

struct D3D11Backend::Impl {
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

  // D3D11 limits a structured buffer's stride to 2048 bytes: a larger element (the 16 KiB
  // marching-cubes table) is made an array of 4-byte words, StructuredBuffer<int> in HLSL.
  static constexpr std::uint32_t kMaxStride = 2048;
  static std::uint32_t stride_of(const BufferDesc& d) { return d.element_size <= kMaxStride ? d.element_size : 4u; }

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

  static DXGI_FORMAT dxgi_format(TexelFormat f);

  // The GpuBackend's plan, mesh capacities, lowered passes and timings (gpu_backend.h), which
  // this device lowers.
  const Plan& plan;
  const MeshCapacity& mesh;
  const std::vector<PassDesc>& lowered;
  std::vector<PassTiming>& timings;  // and the geometry-shader draw's last, with a surface
  const std::size_t n_step_passes;
  D3D11Options options;

  Com<ID3D11Device> device;
  Com<ID3D11DeviceContext> ctx;
  Com<ID3D11InfoQueue> info_queue;
  D3D_FEATURE_LEVEL level{};
  std::string adapter_name;

  std::array<Buffer, kResourceIdCount> buffers{};
  Com<ID3D11Buffer> args;        // copy of SurfCounts, readable as indirect arguments
  Com<ID3D11Buffer> solve_args;  // copy of Solve (a DFSPH solve's loop), likewise
  Com<ID3D11Buffer> staging;     // CPU-readable, as large as the largest readback
  std::uint64_t staging_bytes = 0;

  std::vector<Com<ID3D11ComputeShader>> shaders;  // one per lowered pass

  Com<ID3D11Query> disjoint;
  // 2 per lowered pass, 2 for the geometry-shader draw, then 2 a dispatch of the step (step_sequence)
  std::vector<Com<ID3D11Query>> stamps;
  std::vector<std::size_t> step_sequence;  // Plan::step_sequence

  // The geometry-shader route (Plan::surface_geometry).
  Com<ID3D11VertexShader> points_vs;
  Com<ID3D11GeometryShader> surface_gs;
  Com<ID3D11Query> so_stats;
  Com<ID3D11Buffer> so_buffer;  // captured SurfaceVertex, 3 per triangle
  std::uint64_t so_vertices = 0;

  static constexpr double kTimeoutS = 120.0;  // a query not answered by then is an error, not a hang

  Impl(const Plan& p, const MeshCapacity& m, const std::vector<PassDesc>& passes, std::vector<PassTiming>& t,
       std::size_t n_step, const D3D11Options& o);

  // ---- device (d3d11_backend.cpp) ---------------------------------------------------------------

  void adopt_device();
  void create_device();
  void make_device();
  void describe_device();
  void check_capacity() const;

  std::string call(const char* what, const std::string& name) const { return std::string(what) + " (" + name + ")"; }
  void check(HRESULT hr, const std::string& what) const { d3d::check(hr, what.c_str(), device.get()); }

  // ---- buffers (d3d11_resources.cpp) ------------------------------------------------------------

  void check_created(HRESULT hr, std::uint64_t bytes, const char* what, const std::string& name, const char* fn) const;
  // `create()`'s HRESULT, or E_OUTOFMEMORY without calling it where `bytes` would pass
  // options.memory_budget; counts what was created.
  template <class Create>
  HRESULT budgeted(std::uint64_t bytes, Create&& create) {
    if (options.memory_budget && created_bytes + bytes > *options.memory_budget) return E_OUTOFMEMORY;
    const HRESULT hr = create();
    if (SUCCEEDED(hr)) created_bytes += bytes;
    return hr;
  }
  std::uint64_t created_bytes = 0;
  Buffer make_texture(const BufferDesc& d);
  Buffer make_sampler(const BufferDesc& d);
  Buffer make_buffer(const BufferDesc& d);
  Buffer make_typed(const BufferDesc& d);

  Buffer& buf(ResourceId id) { return buffers[static_cast<std::size_t>(id)]; }
  void create_buffers();
  void resize_buffer(ResourceId id, std::uint64_t count);
  void ensure_staging(std::uint64_t bytes);

  // ---- shaders (d3d11_backend.cpp) --------------------------------------------------------------

  void create_shaders();
  void create_queries();

  // ---- passes (d3d11_backend.cpp) ---------------------------------------------------------------

  void copy_args();

  // One binding of a compute pass at its register (Binding::reg), or (bound = false) that register
  // cleared: the constant buffer b<reg>, the UAV u<reg>, the sampler s<reg>, or the SRV t<reg> of
  // a buffer read or a texture sampled.
  bool typed(const Binding& b) const { return plan.buffer(b.buffer).kind == ResourceKind::Typed; }
  std::size_t view(const Binding& b) const { return static_cast<std::size_t>(view_format(b, plan.buffer(b.buffer))); }
  void bind_cs(const Binding& b, bool bound);
  void dispatch(std::size_t i);
  void run(std::size_t begin, std::size_t end);
  void run_step();  // the step's passes with each DFSPH solve's iterations unrolled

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
  void collect_timings(std::size_t begin, std::size_t end, std::size_t t0 = SIZE_MAX);
  std::vector<std::string> debug_messages() const;

  // ---- transfers (d3d11_resources.cpp) ----------------------------------------------------------

  void upload(ResourceId id, const std::vector<std::byte>& bytes, std::uint64_t offset = 0);
  std::vector<std::byte> download_texture(const BufferDesc& d);
  std::vector<std::byte> download(ResourceId id, std::optional<std::uint64_t> limit = std::nullopt);

  // ---- the geometry-shader route (d3d11_geometry.cpp) -------------------------------------------

  void grow_so(std::uint64_t vertices);
  void draw_geometry();
  SurfaceMesh surface_geometry_shader();
};

}  // namespace fluid
