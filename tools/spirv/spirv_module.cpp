// spirv_module.cpp - reads a SPIR-V module's interface and holds it to its pass (spirv_module.h).
#include "spirv_module.h"

#include <algorithm>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace fluid::vk {

SpirvModule inspect_spirv(std::span<const std::uint32_t> code) {
  if (code.size() <= 5 || code[0] != 0x07230203u) throw std::runtime_error("not a SPIR-V module (no magic number)");
  enum : std::uint32_t {
    kOpName = 5,
    kOpEntryPoint = 15,
    kOpExecutionMode = 16,
    kOpCapability = 17,
    kOpTypeInt = 21,
    kOpTypeFloat = 22,
    kOpTypeImage = 25,
    kOpTypeSampler = 26,
    kOpTypeSampledImage = 27,
    kOpTypePointer = 32,
    kOpFunction = 54,
    kOpFunctionCall = 57,
    kOpVariable = 59,
    kOpImageTexelPointer = 60,
    kOpLoad = 61,
    kOpStore = 62,
    kOpAccessChain = 65,
    kOpInBoundsAccessChain = 66,
    kOpArrayLength = 68,
    kOpDecorate = 71,
    kOpMemberDecorate = 72,
    kOpAtomicFirst = 227,
    kOpAtomicLast = 242,
  };
  SpirvModule m;
  std::map<std::uint32_t, std::uint32_t> binding_of, pointee_of, type_of, class_of;  // variable / pointer ids
  std::set<std::uint32_t> block, non_writable;                                       // struct type ids
  std::set<std::uint32_t> floats, uints, images_2d, samplers, used;           // type ids; ids used as pointers in code
  std::map<std::uint32_t, std::pair<std::uint32_t, TexelFormat>> texel_type;  // buffer image type -> Sampled, format
  std::map<std::uint32_t, std::string> name_of;                               // id -> OpName
  std::vector<std::uint32_t> variables;                                       // in declaration order
  bool in_code = false;
  for (std::size_t i = 5; i < code.size();) {
    const std::uint32_t n = code[i] >> 16, op = code[i] & 0xffffu;
    if (n == 0 || i + n > code.size()) throw std::runtime_error("malformed SPIR-V at word " + std::to_string(i));
    const std::uint32_t* w = &code[i];
    in_code = in_code || op == kOpFunction;
    // Where the code reads or writes through a pointer (a resource variable, directly).
    if (in_code) {
      if (op == kOpLoad || op == kOpAccessChain || op == kOpInBoundsAccessChain || op == kOpArrayLength ||
          op == kOpImageTexelPointer || (op >= kOpAtomicFirst && op <= kOpAtomicLast))
        used.insert(w[3]);
      if (op == kOpStore) used.insert(w[1]);
      if (op == kOpFunctionCall)
        for (std::uint32_t k = 4; k < n; ++k) used.insert(w[k]);
    }
    if (op == kOpName && n > 2) {
      const char* text = reinterpret_cast<const char*>(w + 2);
      name_of[w[1]] = std::string(text, strnlen(text, (n - 2) * 4));
    }
    if (op == kOpTypeFloat && w[2] == 32) floats.insert(w[1]);
    // A sampled (Sampled = 1) 2D (Dim = 1) image of float, no array, single-sampled: Texture2D.
    if (op == kOpTypeImage && floats.count(w[2]) && w[3] == 1 && w[5] == 0 && w[6] == 0 && w[7] == 1)
      images_2d.insert(w[1]);
    if (op == kOpTypeInt && w[2] == 32 && w[3] == 0) uints.insert(w[1]);
    // A buffer image (Dim = 5) of float or uint: a texel buffer, sampled (1, Buffer<T>: read) or
    // storage (2, RWBuffer<T>: read-write), of format Rgba32f (1), R32f (3), R32ui (33) or Rgba32ui (30), or
    // Unknown (0: GLSL's samplerBuffer, which says no format; wrapped in an OpTypeSampledImage).
    if (op == kOpTypeImage && (floats.count(w[2]) || uints.count(w[2])) && w[3] == 5 && n > 8)
      texel_type[w[1]] = {w[7], w[8] == 1    ? TexelFormat::R32G32B32A32Float
                                : w[8] == 3  ? TexelFormat::R32Float
                                : w[8] == 33 ? TexelFormat::R32Uint
                                : w[8] == 30 ? TexelFormat::R32G32B32A32Uint
                                             : TexelFormat::None};
    if (op == kOpTypeSampledImage && texel_type.count(w[2])) texel_type[w[1]] = texel_type.at(w[2]);
    if (op == kOpTypeSampler) samplers.insert(w[1]);
    if (op == kOpEntryPoint) m.model = w[1];
    if (op == kOpCapability && w[1] == 53) m.xfb = true;  // TransformFeedback
    if (op == kOpExecutionMode) {
      if (w[2] == 17) m.local_size = w[3];       // LocalSize
      if (w[2] == 26) m.output_vertices = w[3];  // OutputVertices
      if (w[2] == 29) m.triangle_strip = true;   // OutputTriangleStrip
      if (w[2] == 11) m.xfb = true;              // Xfb
    }
    if (op == kOpDecorate) {
      if (w[2] == 33) binding_of[w[1]] = w[3];                   // Binding
      if (w[2] == 2) block.insert(w[1]);                         // Block: a uniform block (BufferBlock is 3)
      if (w[2] == 35 || w[2] == 36 || w[2] == 37) m.xfb = true;  // Offset (on a variable), XfbBuffer, XfbStride
    }
    if (op == kOpMemberDecorate && w[3] == 24) non_writable.insert(w[1]);  // NonWritable
    if (op == kOpTypePointer) pointee_of[w[1]] = w[3];
    if (op == kOpVariable) type_of[w[2]] = w[1], class_of[w[2]] = w[3], variables.push_back(w[2]);
    i += n;
  }
  std::set<std::uint32_t> taken;  // slots of a used variable
  for (const auto& [var, slot] : binding_of) {
    const auto type_it = type_of.find(var);
    if (type_it == type_of.end() || !pointee_of.count(type_it->second))
      throw std::runtime_error("malformed SPIR-V: binding " + std::to_string(slot) + " is not on a resource variable");
    const std::uint32_t type = pointee_of.at(type_it->second);
    // A uniform block: storage class Uniform (2) with Block; storage buffers are Uniform with
    // BufferBlock (glslang's HLSL) or StorageBuffer (12) with Block (its GLSL, SPIR-V 1.3);
    // textures and samplers are UniformConstant (0) images and samplers.
    const bool uniform = class_of.at(var) == 2 && block.count(type);
    if (name_of.count(var) && !name_of.at(var).empty()) m.slot_of[name_of.at(var)] = slot;  // every variable
    const bool image = images_2d.count(type) > 0, sampler = samplers.count(type) > 0;
    const auto texel = texel_type.find(type);
    if (m.bindings.count(slot)) {  // a second variable at the slot: keep the used one
      m.unused_aliases.insert(slot);
      if (taken.count(slot) || !used.count(var)) continue;
      m.images.erase(slot), m.samplers.erase(slot), m.texel_buffers.erase(slot);
    }
    if (used.count(var)) taken.insert(slot);
    if (name_of.count(var)) m.names[slot] = name_of.at(var);
    if (image) m.images.insert(slot);
    if (sampler) m.samplers.insert(slot);
    if (texel != texel_type.end()) {
      m.texel_buffers[slot] = texel->second.second;
      m.bindings[slot] = texel->second.first == 1 ? Access::Read : Access::ReadWrite;
      continue;
    }
    m.bindings[slot] = uniform                    ? Access::Uniform
                       : image || sampler         ? Access::Sampled
                       : non_writable.count(type) ? Access::Read
                                                  : Access::ReadWrite;
  }
  for (const std::uint32_t var : variables)
    if (binding_of.count(var) && m.bindings.count(binding_of.at(var)) &&
        std::find(m.order.begin(), m.order.end(), binding_of.at(var)) == m.order.end())
      m.order.push_back(binding_of.at(var));
  return m;
}

std::map<std::uint32_t, Access> declared_bindings(const PassDesc& pass, const SpirvModule& m) {
  std::map<std::uint32_t, Access> out;
  for (const Binding& b : pass.bindings)
    if (b.access != Access::Uniform || m.bindings.count(b.slot)) out[b.slot] = b.access;
  return out;
}

std::string describe_bindings(const std::map<std::uint32_t, Access>& bindings) {
  std::ostringstream s;
  for (const auto& [slot, access] : bindings)
    s << " " << slot
      << (access == Access::Uniform   ? "b"
          : access == Access::Read    ? "t"
          : access == Access::Sampled ? "s"
                                      : "u");
  return s.str();
}

std::string module_mismatch(const PassDesc& pass, const std::vector<BufferDesc>& buffers, const SpirvModule& m) {
  std::ostringstream s;
  const std::string who = "pass '" + pass.name + "' (shader '" + shader_stem(pass.shader) + "'): ";
  const bool compute = m.model == 5u;
  if (compute && m.local_size != pass.group_size)
    s << who << "the module's group size is " << m.local_size << ", the plan dispatches groups of " << pass.group_size
      << "; ";
  const auto want = declared_bindings(pass, m);
  if (m.bindings != want)
    s << who << "the module binds" << describe_bindings(m.bindings) << ", the plan" << describe_bindings(want)
      << " (slot and b parameters, t read-only, u read-write, s texture or sampler); ";
  std::set<std::uint32_t> textures, samplers;
  for (const Binding& b : pass.bindings)
    for (const BufferDesc& d : buffers)
      if (d.id == b.buffer) {
        if (d.kind == ResourceKind::Texture2D) textures.insert(b.slot);
        if (d.kind == ResourceKind::Sampler) samplers.insert(b.slot);
      }
  if (m.images != textures || m.samplers != samplers)
    s << who << "the module's textures and samplers are not at the plan's texture and sampler slots; ";
  std::map<std::uint32_t, TexelFormat> typed;
  for (const Binding& b : pass.bindings)
    for (const BufferDesc& d : buffers)
      if (d.id == b.buffer && d.kind == ResourceKind::Typed) typed[b.slot] = view_format(b, d);
  // (A module's texel buffer of no declared format, GLSL's samplerBuffer, takes any.)
  bool same = m.texel_buffers.size() == typed.size();
  for (const auto& [slot, f] : m.texel_buffers)
    same = same && typed.count(slot) && (f == TexelFormat::None || f == typed.at(slot));
  if (!same) {
    s << who << "the module's typed buffers (Buffer<T> / RWBuffer<T>) are";
    for (const auto& [slot, f] : m.texel_buffers) s << " " << slot << ":" << format_name(f);
    s << ", the plan's";
    for (const auto& [slot, f] : typed) s << " " << slot << ":" << format_name(f);
    s << "; ";
  }
  if (!m.unused_aliases.empty()) s << who << "the module declares slot " << *m.unused_aliases.begin() << " twice; ";
  std::string out = s.str();
  if (!out.empty()) out.resize(out.size() - 2);
  return out;
}

}  // namespace fluid::vk
