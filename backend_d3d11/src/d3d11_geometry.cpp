// d3d11_geometry.cpp - the Direct3D 11 backend's geometry-shader route (Plan::surface_geometry):
// the surface passes up to the field, then points through a geometry shader, captured by stream
// output as a triangle soup.
#include "d3d11_backend_impl.h"

#include <cstring>

namespace fluid {

void D3D11Backend::Impl::grow_so(std::uint64_t vertices) {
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
void D3D11Backend::Impl::draw_geometry() {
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

SurfaceMesh D3D11Backend::Impl::surface_geometry_shader() {
  if (plan.surface_passes.empty())
    throw std::logic_error(
        "surface_geometry_shader: the plan has no surface passes (build it with PlanOptions::surface; through "
        "fluid::Simulation, SimulationOptions::surface or the scene's output.surface)");
  const std::size_t field_end = n_step_passes + plan.field_passes();
  if (so_vertices == 0) grow_so(3ull * mesh.triangles);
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

}  // namespace fluid
