// spirv_module.h - what a compiled SPIR-V module declares (entry point, group size, resource
// bindings), read from its instructions, and the check of a module against the pass it runs.
// The build reads every compiled shader with it (tools/shader_bindings) into the table of its
// bindings that the plan's passes are made from; the tests hold each module to its pass.
#pragma once

#include "fluid/plan.h"

#include <cstdint>
#include <map>
#include <set>
#include <span>
#include <string>
#include <vector>

namespace fluid::vk {

struct SpirvModule {
  std::uint32_t model = ~0u;                 // OpEntryPoint's execution model (0 vertex, 3 geometry, 5 compute)
  std::uint32_t local_size = 0;              // LocalSize x (compute)
  std::uint32_t output_vertices = 0;         // OutputVertices (geometry)
  bool triangle_strip = false;               // OutputTriangleStrip (geometry)
  bool xfb = false;                          // capability TransformFeedback, execution mode Xfb or Xfb decorations
  std::map<std::uint32_t, Access> bindings;  // slot -> uniform / read-only / read-write / sampled
  std::set<std::uint32_t> images;            // slots of sampled 2D float images (Access::Sampled)
  std::set<std::uint32_t> samplers;          // slots of samplers (Access::Sampled)
  std::map<std::uint32_t, TexelFormat>
      texel_buffers;  // slots of texel buffers (typed views), their formats (None: not declared)
  // Slots declared twice, by a variable the code never uses beside the one it does (which is
  // the one in `bindings`): a Vulkan pipeline checks only what its shader uses, Direct3D's
  // compilers reject two resources at one register.
  std::set<std::uint32_t> unused_aliases;
  std::vector<std::uint32_t> order;              // the slots in the order the module declares their variables
  std::map<std::uint32_t, std::string> names;    // slot -> its variable's name (OpName), where the module names it
  std::map<std::string, std::uint32_t> slot_of;  // every named variable's slot (aliases too), to match a second compile
};

// Reads a module; throws std::runtime_error for words that are not SPIR-V.
SpirvModule inspect_spirv(std::span<const std::uint32_t> code);

// The pass's bindings as a module declares them: glslang drops a parameter block that the
// shader never reads, so the plan's is left out where the module has none.
std::map<std::uint32_t, Access> declared_bindings(const PassDesc& pass, const SpirvModule& m);

// What is wrong with running `m` for `pass` (a compute pass, or the geometry stage of the
// geometry-shader route) over the plan's resources `buffers`: another group size, a binding the
// plan does not make or makes with another access (a read-only buffer, a read-write one, a
// texture, a sampler, the parameters), a typed buffer viewed in another format or not as one, a
// slot declared twice. Empty when nothing is.
std::string module_mismatch(const PassDesc& pass, const std::vector<BufferDesc>& buffers, const SpirvModule& m);

// " 0b 2t 5u 12s": bindings as slots and register classes, for messages.
std::string describe_bindings(const std::map<std::uint32_t, Access>& bindings);

}  // namespace fluid::vk
