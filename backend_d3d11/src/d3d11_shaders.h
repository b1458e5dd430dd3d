// d3d11_shaders.h - the shaders compiled to DXBC at build time (fluid/dxbc.h), the options'
// replacements, and each compiled shader's resources held against its pass (D3DReflect).
#pragma once

#include "d3d11_check.h"
#include "fluid/dxbc.h"
#include "fluid/plan.h"

#include <map>
#include <span>
#include <string>
#include <vector>

namespace fluid::d3d {

// The DXBC a pass runs: the embedded blob of its HLSL file for the profile (cs_5_0, vs_5_0,
// gs_5_0), or the replacement D3D11Options::shaders / shader_dir gives for its stem.
class ShaderTable {
 public:
  explicit ShaderTable(const D3D11Options& options);
  // Throws D3D11Error naming the shader when there is none, or the embedded one was compiled
  // for another profile, or a replacement file cannot be read.
  std::span<const unsigned char> code(ShaderId id, const char* profile);
  // Where code() came from, for messages: "shaders_hlsl/density.hlsl (cs_5_0, embedded)".
  std::string origin(ShaderId id, const char* profile) const;

 private:
  const D3D11Options& options_;
  std::map<std::string, std::vector<unsigned char>> replaced_;  // by stem, read once
  std::map<std::string, std::string> replaced_from_;
};

// What the backend binds for one of a pass's bindings: the resource's kind, a structured
// buffer's stride (bytes), a texture's channels.
struct BoundResource {
  ResourceKind kind = ResourceKind::Storage;
  std::uint32_t stride = 0;
  std::uint32_t channels = 0;
  std::string name;                      // the plan's name of the resource
  TexelFormat view = TexelFormat::None;  // a typed buffer's view format for the binding
};

// Every resource the compiled shader declares must be bound by the pass at that register
// (Binding::reg, assign_registers in core/src/plan/plan.cpp) with the matching kind (b: Uniform; t:
// Read, a StructuredBuffer or a typed buffer's Buffer<T>, or Sampled, a Texture2D; u: ReadWrite,
// a RWStructuredBuffer or a typed buffer's RWBuffer<T>; s: Sampled, a sampler) and,
// for structured buffers, the buffer's stride, for textures a float Texture2D of the texture's
// channels; a compute shader's thread-group size must be the pass's group size. `bound[i]` is
// what the backend binds for pass.bindings[i]. `origin` names the blob in messages. Throws
// D3D11Error naming the pass, the shader, the register and both sides.
void check_resources(std::span<const unsigned char> code, const std::string& origin, const PassDesc& pass, bool compute,
                     const std::vector<BoundResource>& bound);

}  // namespace fluid::d3d
