// shader_bindings.h - what each compiled shader declares, read from it at build time
// (tools/shader_bindings, over the SPIR-V of shaders_hlsl/): its group size and its bindings,
// each held there to the resource table (fluid/resources.def). build_plan makes every pass's
// bindings from its shader's, so that a pass binds exactly what its shader declares.
#pragma once

#include "fluid/plan.h"

#include <cstdint>
#include <span>

namespace fluid {

struct ShaderBinding {
  std::uint32_t slot;  // the SPIR-V binding; a resource's slot or a role's (resources.def)
  Access access;
  TexelFormat format;  // a typed view in another format than its buffer's; None: the buffer's own
  std::uint32_t reg;   // the Direct3D 11 register: b0, t<slot>, s<slot - FLUID_SAMPLER_SLOT_BASE>, u<its FLUID_UAV reg>
};

struct ShaderInterface {
  std::uint32_t group_size;                 // local size x of a compute shader; 0 for the other stages
  std::span<const ShaderBinding> bindings;  // in the order the shader declares them
};

// The shader's interface; group size 0 and no bindings for a stage that is not reflected (the
// drawn route's GLSL fragment stage).
ShaderInterface shader_interface(ShaderId id);

}  // namespace fluid
