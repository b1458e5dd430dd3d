// d3d11_shaders.cpp - the build-time DXBC by pass, and the compiled resources held against the
// plan (D3DReflect, from the d3dcompiler_47.dll that is part of Windows).
#include "d3d11_shaders.h"

#include <d3d11shader.h>
#include <d3dcompiler.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace fluid::d3d {

namespace {

// IID_ID3D11ShaderReflection of d3dcompiler_47, spelt out so that no GUID library is needed.
constexpr GUID kIidShaderReflection = {0x8d536ca1, 0x0cca, 0x4956, {0xa8, 0x37, 0x78, 0x69, 0x63, 0x75, 0x55, 0x84}};

template <class T>
struct Released {
  T* p = nullptr;
  ~Released() {
    if (p) p->Release();
  }
};

const char* kind_name(Access a) {
  switch (a) {
    case Access::Uniform: return "a constant buffer (b)";
    case Access::Read: return "read-only (t)";
    case Access::ReadWrite: return "read-write (u)";
    case Access::Sampled: return "sampled (a texture t or a sampler s)";
  }
  return "?";
}

// The register file of a binding: b (the parameters), u (written), s (a sampler), t (read).
char register_file(const Binding& b, ResourceKind kind) {
  switch (b.access) {
    case Access::Uniform: return 'b';
    case Access::ReadWrite: return 'u';
    case Access::Read: return 't';
    case Access::Sampled: return kind == ResourceKind::Sampler ? 's' : 't';
  }
  return '?';
}

}  // namespace

ShaderTable::ShaderTable(const D3D11Options& options) : options_(options) {
  for (const auto& [stem, code] : options.shaders) {
    replaced_[stem] = code;
    replaced_from_[stem] = "D3D11Options::shaders";
  }
}

std::span<const unsigned char> ShaderTable::code(ShaderId id, const char* profile) {
  const std::string stem = shader_stem(id);
  if (const auto it = replaced_.find(stem); it != replaced_.end()) return it->second;
  if (!options_.shader_dir.empty()) {
    const std::string path = (std::filesystem::path(options_.shader_dir) / (stem + ".dxbc")).string();
    std::ifstream in(path, std::ios::binary);
    if (in) {
      std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (in.bad()) throw D3D11Error("shader '" + stem + "': cannot read " + path);
      replaced_from_[stem] = path;
      return replaced_[stem] = std::move(bytes);
    }
  }
  std::string have;
  for (const EmbeddedDxbc& e : hlsl_dxbc()) {
    if (e.stem == stem) {
      if (e.profile != profile)
        throw D3D11Error("shader '" + stem + "': the embedded one (shaders_hlsl/" + std::string(e.file) +
                         ") was compiled for " + std::string(e.profile) + ", the backend runs it as " + profile);
      return e.code;
    }
    have += (have.empty() ? "" : ", ") + std::string(e.stem);
  }
  throw D3D11Error("shader '" + stem + "' (" + profile + "): no DXBC of it is embedded (the build compiled: " +
                   (have.empty() ? "none" : have) + "; shaders_hlsl/Shaders.cmake lists them)");
}

std::string ShaderTable::origin(ShaderId id, const char* profile) const {
  const std::string stem = shader_stem(id);
  if (const auto it = replaced_from_.find(stem); it != replaced_from_.end())
    return "the DXBC of " + stem + " from " + it->second;
  for (const EmbeddedDxbc& e : hlsl_dxbc())
    if (e.stem == stem) return "shaders_hlsl/" + std::string(e.file) + " (" + profile + ", compiled at build time)";
  return stem + " (" + profile + ")";
}

void check_resources(std::span<const unsigned char> code, const std::string& origin, const PassDesc& pass, bool compute,
                     const std::vector<BoundResource>& bound) {
  Released<ID3D11ShaderReflection> refl;
  const std::string who =
      "pass '" + pass.name + "' (shader " + std::string(shader_stem(pass.shader)) + ", " + origin + ")";
  const HRESULT hr = D3DReflect(code.data(), code.size(), kIidShaderReflection, reinterpret_cast<void**>(&refl.p));
  if (FAILED(hr) || !refl.p)
    throw D3D11Error(who + " is not a readable DXBC shader: D3DReflect returned " + hresult_text(hr));
  D3D11_SHADER_DESC desc{};
  check(refl.p->GetDesc(&desc), ("ID3D11ShaderReflection::GetDesc of " + who).c_str());
  // The pass's registers, for messages: "u0 cell_count, u1 step".
  std::string registers;
  for (std::size_t i = 0; i < pass.bindings.size(); ++i)
    registers += (registers.empty() ? "" : ", ") + std::string(1, register_file(pass.bindings[i], bound[i].kind)) +
                 std::to_string(pass.bindings[i].reg) + " " + bound[i].name;
  for (UINT i = 0; i < desc.BoundResources; ++i) {
    D3D11_SHADER_INPUT_BIND_DESC r{};
    check(refl.p->GetResourceBindingDesc(i, &r), ("ID3D11ShaderReflection::GetResourceBindingDesc of " + who).c_str());
    Access want;
    char reg;
    switch (r.Type) {
      case D3D_SIT_CBUFFER: want = Access::Uniform, reg = 'b'; break;
      case D3D_SIT_STRUCTURED: want = Access::Read, reg = 't'; break;
      case D3D_SIT_UAV_RWSTRUCTURED: want = Access::ReadWrite, reg = 'u'; break;
      case D3D_SIT_TEXTURE:  // a Texture2D sampled, or a typed buffer read (Buffer<T>)
        want = r.Dimension == D3D_SRV_DIMENSION_BUFFER ? Access::Read : Access::Sampled, reg = 't';
        break;
      case D3D_SIT_UAV_RWTYPED: want = Access::ReadWrite, reg = 'u'; break;  // RWBuffer<T>
      case D3D_SIT_SAMPLER: want = Access::Sampled, reg = 's'; break;
      default:
        throw D3D11Error(who + " declares '" + r.Name + "' at register " + std::to_string(r.BindPoint) +
                         " as a resource of D3D_SHADER_INPUT_TYPE " + std::to_string(int(r.Type)) +
                         "; this backend binds constant buffers (b), StructuredBuffer, Buffer<T> and Texture2D "
                         "(t), RWStructuredBuffer and RWBuffer<T> (u) and samplers (s) only");
    }
    const std::string declared = std::string("'") + r.Name + "' at " + reg + std::to_string(r.BindPoint);
    std::size_t k = 0;
    while (k < pass.bindings.size() &&
           !(pass.bindings[k].reg == r.BindPoint && register_file(pass.bindings[k], bound[k].kind) == reg))
      ++k;
    if (k == pass.bindings.size())
      throw D3D11Error(who + " declares " + declared + ", which the pass does not bind (it binds " + registers + ")");
    const Binding& b = pass.bindings[k];
    const BoundResource& res = bound[k];
    if (b.access != want)
      throw D3D11Error(who + " declares " + declared + " but the pass binds " + res.name + " there as " +
                       kind_name(b.access) +
                       (b.access == Access::Sampled ? " " + std::string(resource_kind_name(res.kind)) : ""));
    if (r.BindCount != 1)
      throw D3D11Error(who + " declares " + declared + " as an array of " + std::to_string(r.BindCount));
    const bool structured = r.Type == D3D_SIT_STRUCTURED || r.Type == D3D_SIT_UAV_RWSTRUCTURED;
    if (structured && r.NumSamples != res.stride)
      throw D3D11Error(who + " declares " + declared + " with a stride of " + std::to_string(r.NumSamples) +
                       " bytes; the pass binds " + res.name + " there, whose elements are " +
                       std::to_string(res.stride) + " bytes");
    // A typed view (Buffer<T> / RWBuffer<T>), of a typed buffer only, of float texels (uint for an
    // R32_UINT view). (The channels are the view's format's: vkd3d-shader declares four whatever
    // T is.)
    const bool typed =
        r.Type == D3D_SIT_UAV_RWTYPED || (r.Type == D3D_SIT_TEXTURE && r.Dimension == D3D_SRV_DIMENSION_BUFFER);
    const D3D_RESOURCE_RETURN_TYPE returns =
        res.view == TexelFormat::R32Uint || res.view == TexelFormat::R32G32B32A32Uint ? D3D_RETURN_TYPE_UINT
                                                                                      : D3D_RETURN_TYPE_FLOAT;
    if (typed != (res.kind == ResourceKind::Typed) || (typed && r.ReturnType != returns))
      throw D3D11Error(
          who + " declares " + declared +
          (typed ? " as a typed buffer of return type " + std::to_string(int(r.ReturnType)) : " as no typed buffer") +
          "; the pass binds " + res.name + " there, a " + resource_kind_name(res.kind) +
          (res.kind == ResourceKind::Typed
               ? std::string(" viewed as ") + format_name(res.view) + " (Buffer<T> / RWBuffer<T>)"
               : std::string()));
    if (r.Type == D3D_SIT_TEXTURE && !typed) {
      const std::uint32_t channels = ((r.uFlags & D3D_SIF_TEXTURE_COMPONENTS) >> 2) + 1;
      if (r.Dimension != D3D_SRV_DIMENSION_TEXTURE2D || r.ReturnType != D3D_RETURN_TYPE_FLOAT ||
          channels != res.channels)
        throw D3D11Error(who + " declares " + declared + " as a texture of dimension " +
                         std::to_string(int(r.Dimension)) + ", return type " + std::to_string(int(r.ReturnType)) +
                         " and " + std::to_string(channels) + " channels; the pass binds a Texture2D of " +
                         std::to_string(res.channels) +
                         " float channels (D3D_SRV_DIMENSION_TEXTURE2D, D3D_RETURN_TYPE_FLOAT)");
    }
  }
  if (compute) {
    UINT x = 0, y = 0, z = 0;
    refl.p->GetThreadGroupSize(&x, &y, &z);
    if (x * y * z != pass.group_size)
      throw D3D11Error(who + " has numthreads(" + std::to_string(x) + ", " + std::to_string(y) + ", " +
                       std::to_string(z) + "), the pass dispatches groups of " + std::to_string(pass.group_size));
  }
}

}  // namespace fluid::d3d
