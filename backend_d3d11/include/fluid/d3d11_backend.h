// d3d11_backend.h - lowers a Plan to Direct3D 11 compute (Shader Model 5, the paper's target):
// structured buffers with SRV and UAV views (the terrain's maps: textures with SRVs, and their
// sampler), one compute shader per pass bound at the plan's registers (Binding::reg: at most 8
// UAVs a pass, feature level 11_0), SRV/UAV hazards avoided by unbinding after every pass,
// timestamp queries per pass. The HLSL of shaders_hlsl/ is compiled to DXBC at build time and
// embedded (fluid/dxbc.h). Windows only; no D3D11 type leaks out of this header.
#pragma once

#include "fluid/gpu_backend.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

// The host program's device and immediate context (d3d11.h's COM interfaces), declared here so
// that a host can hand them over without this header including d3d11.h.
struct ID3D11Device;
struct ID3D11DeviceContext;

namespace fluid {

// Any failed Direct3D call (the message names the call and its HRESULT), a shader that is missing
// or not valid DXBC (its name), or a shader whose resources disagree with its pass description.
class D3D11Error : public DeviceError {
 public:
  using DeviceError::DeviceError;
};

// No Direct3D 11 device: no adapter, no d3d11.dll, the adapter index out of range, or a device
// below feature level 11_0 (compute shaders with UAVs, the paper's hardware class)
// (DeviceError::unavailable).
class NoD3D11DeviceError : public D3D11Error {
 public:
  explicit NoD3D11DeviceError(const std::string& what) : D3D11Error(what, Kind::Unavailable) {}
};

struct D3D11Options {
  bool warp = false;         // the WARP software rasteriser instead of a hardware adapter
  int adapter_index = -1;    // DXGI adapter (IDXGIFactory1::EnumAdapters1); -1: the default one
  bool debug_layer = false;  // D3D11_CREATE_DEVICE_DEBUG, its messages in debug_messages()
  // DXBC that replaces the build's, by shader stem ("density", "surface_points"): for tests.
  std::vector<std::pair<std::string, std::vector<unsigned char>>> shaders;
  // A folder whose <stem>.dxbc files replace the build's (fluidsim --shader-dir): to try a shader
  // compiled by hand (fxc or vkd3d-compiler, as cmake/FluidDxbc.cmake does) without rebuilding.
  std::string shader_dir{};
  // The bytes of buffers and textures this backend may create, counted as each is created (over
  // its life: a buffer grown counts again); a creation past it fails as the device's own
  // E_OUTOFMEMORY would (a D3D11Error, DeviceError::unavailable, naming the buffer and its size).
  // Default: no bound but the device's. For testing the failure path.
  std::optional<std::uint64_t> memory_budget{};
  // The host's own device, to run on instead of making one (an engine's renderer device): the
  // backend holds a reference to it (AddRef) for its lifetime and makes every resource on it.
  // Its feature level must be 11_0 or above. With `host_context` null the device's immediate
  // context is used; a context given must be that device's immediate context. Not together
  // with `warp` or `adapter_index`; with `debug_layer`, the host must have made the device with
  // D3D11_CREATE_DEVICE_DEBUG.
  //
  // What the host must know: the backend works on that immediate context from the thread that
  // calls it (the context is not thread-safe). Each pass binds its compute shader, constant
  // buffer, SRVs, UAVs and samplers to the compute stage and unbinds them all after it, leaving
  // the compute stage empty; the geometry-shader route (surface_geometry_shader) likewise sets
  // and then clears the vertex, geometry and pixel shaders and the stream-output target, and
  // leaves the input layout null and the topology a point list. A host sets its own state again
  // after a call into the simulation. The immediate context orders the backend's work before
  // the host's later commands on it: no fence or barrier is needed.
  ID3D11Device* host_device = nullptr;
  ID3D11DeviceContext* host_context = nullptr;
};

class D3D11Backend final : public GpuBackend {
 public:
  D3D11Backend(Plan plan, const D3D11Options& options = {});
  ~D3D11Backend() override;
  D3D11Backend(const D3D11Backend&) = delete;
  D3D11Backend& operator=(const D3D11Backend&) = delete;

  std::string name() const override { return "d3d11"; }
  std::string device_name() const override;

  // The same surface by the paper's route (as VulkanBackend::surface_geometry_shader): the
  // surface passes up to the field, then a DrawInstancedIndirect of points through a geometry
  // shader with stream output. Triangle i (vertices 3i..3i+2, not welded) is triangle i of
  // extract_surface().
  SurfaceMesh surface_geometry_shader() override;
  // Always: feature level 11_0 has geometry shaders with stream output.
  bool has_geometry_shader_route() const override { return true; }

  // The particles and the surface mesh on the device (Backend::DeviceBuffers), for a host that
  // draws on the same device. Direct3D 11 cannot bind a structured buffer as a vertex or index
  // buffer, so the handles are the buffers' shader resource views (ID3D11ShaderResourceView*,
  // StructuredBuffer<SurfaceVertex> / <uint> / <gpu::Particle>, interop.h), read in the host's
  // vertex shader by SV_VertexID ("vertex pulling"): Draw(index_count, 0) with
  //   SurfaceVertex v = vertices[indices[vertex_id]];
  // The views stay valid, with that content, until the next call that runs passes; the
  // immediate context orders the host's draw after the passes that wrote them.
  bool has_device_buffers() const override { return true; }
  DeviceBuffers surface_on_device() override;
  DeviceBuffers particles_on_device() override;
  bool adopted_device() const;  // runs on D3D11Options::host_device

  // What the debug layer reported since construction (empty without D3D11Options::debug_layer).
  std::vector<std::string> debug_messages() const;

 protected:
  // The device interface (gpu_backend.h).
  void upload(ResourceId id, const std::vector<std::byte>& bytes, std::uint64_t offset) override;
  std::vector<std::byte> download(ResourceId id, std::optional<std::uint64_t> limit) override;
  void run(std::size_t begin, std::size_t end) override;
  void run_step() override;
  void resize(ResourceId id, std::uint64_t count) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fluid
