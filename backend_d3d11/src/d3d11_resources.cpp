// d3d11_resources.cpp - the Direct3D 11 backend's resources: structured, typed and constant
// buffers with their views, textures and samplers made from the plan's resource list, a buffer
// grown, and the transfers to and from them.
#include "d3d11_backend_impl.h"

#include <algorithm>
#include <cstring>
#include <set>

namespace fluid {

DXGI_FORMAT D3D11Backend::Impl::dxgi_format(TexelFormat f) {
  switch (f) {
    case TexelFormat::R32Float: return DXGI_FORMAT_R32_FLOAT;
    case TexelFormat::R32G32B32A32Float: return DXGI_FORMAT_R32G32B32A32_FLOAT;
    case TexelFormat::R32Uint: return DXGI_FORMAT_R32_UINT;
    case TexelFormat::R32G32B32A32Uint: return DXGI_FORMAT_R32G32B32A32_UINT;
    case TexelFormat::None: break;
  }
  throw std::logic_error("a texture without a texel format");
}

// A resource's creation checked; out of memory is the scene being too large for the device.
void D3D11Backend::Impl::check_created(HRESULT hr, std::uint64_t bytes, const char* what, const std::string& name,
                                       const char* fn) const {
  if (hr == E_OUTOFMEMORY)
    throw D3D11Error("scene too large for the device '" + adapter_name + "': allocating " + std::to_string(bytes) +
                         " bytes for " + what + " '" + name + "' failed with " + d3d::hresult_text(hr) + " (" +
                         std::to_string(created_bytes) + " bytes created already" +
                         (options.memory_budget ? ", of the memory budget's " + std::to_string(*options.memory_budget) +
                                                      " (D3D11Options::memory_budget)"
                                                : std::string()) +
                         ")",
                     DeviceError::Kind::Unavailable);
  check(hr, call(fn, name));
}

// A texture: default usage (set_state writes its texels), an SRV over its one mip level.
D3D11Backend::Impl::Buffer D3D11Backend::Impl::make_texture(const BufferDesc& d) {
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
  check_created(budgeted(b.bytes, [&] { return device->CreateTexture2D(&td, nullptr, b.texture.put()); }), b.bytes,
                "texture", d.name, "ID3D11Device::CreateTexture2D");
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
D3D11Backend::Impl::Buffer D3D11Backend::Impl::make_sampler(const BufferDesc& d) {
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

D3D11Backend::Impl::Buffer D3D11Backend::Impl::make_buffer(const BufferDesc& d) {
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
  check_created(budgeted(b.bytes, [&] { return device->CreateBuffer(&bd, nullptr, b.buffer.put()); }), b.bytes,
                "buffer", d.name, "ID3D11Device::CreateBuffer");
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
D3D11Backend::Impl::Buffer D3D11Backend::Impl::make_typed(const BufferDesc& d) {
  Buffer b;
  b.bytes = (std::max<std::uint64_t>(d.bytes(), 16) + 15) / 16 * 16;
  D3D11_BUFFER_DESC bd{};
  bd.ByteWidth = static_cast<UINT>(b.bytes);
  bd.Usage = D3D11_USAGE_DEFAULT;
  bd.BindFlags = D3D11_BIND_SHADER_RESOURCE | D3D11_BIND_UNORDERED_ACCESS;
  check_created(budgeted(b.bytes, [&] { return device->CreateBuffer(&bd, nullptr, b.buffer.put()); }), b.bytes,
                "buffer", d.name, "ID3D11Device::CreateBuffer");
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

void D3D11Backend::Impl::create_buffers() {
  for (const auto& d : plan.buffers) {
    buf(d.id) = make_buffer(d);
    if (d.indirect) {
      // D3D11 cannot make a structured buffer DRAWINDIRECT_ARGS: the shaders write the
      // structured one, and it is copied here before each indirect dispatch or draw.
      D3D11_BUFFER_DESC bd{};
      bd.ByteWidth = static_cast<UINT>(buf(d.id).bytes);
      bd.Usage = D3D11_USAGE_DEFAULT;
      bd.MiscFlags = D3D11_RESOURCE_MISC_DRAWINDIRECT_ARGS;
      Com<ID3D11Buffer>& target = d.id == ResourceId::Solve ? solve_args : args;
      check(device->CreateBuffer(&bd, nullptr, target.put()),
            call("ID3D11Device::CreateBuffer", d.name + " arguments"));
    }
  }
}

// A buffer made larger (its contents are lost); the passes look their views up when bound.
void D3D11Backend::Impl::resize_buffer(ResourceId id, std::uint64_t count) {
  BufferDesc d = plan.buffer(id);
  d.count = count;
  buf(id) = make_buffer(d);
}

void D3D11Backend::Impl::ensure_staging(std::uint64_t bytes) {
  if (bytes <= staging_bytes) return;
  D3D11_BUFFER_DESC bd{};
  bd.ByteWidth = static_cast<UINT>(bytes);
  bd.Usage = D3D11_USAGE_STAGING;
  bd.CPUAccessFlags = D3D11_CPU_ACCESS_READ;
  check(device->CreateBuffer(&bd, nullptr, staging.put()), "ID3D11Device::CreateBuffer (staging)");
  staging_bytes = bytes;
}

void D3D11Backend::Impl::upload(ResourceId id, const std::vector<std::byte>& bytes, std::uint64_t offset) {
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
std::vector<std::byte> D3D11Backend::Impl::download_texture(const BufferDesc& d) {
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

std::vector<std::byte> D3D11Backend::Impl::download(ResourceId id, std::optional<std::uint64_t> limit) {
  const std::uint64_t held = mesh.held(plan, id).bytes();
  const std::uint64_t size = std::min(limit.value_or(held), held);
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

}  // namespace fluid
