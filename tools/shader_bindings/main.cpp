// fluid_shader_bindings - a build tool: reads every compiled compute and geometry shader's SPIR-V
// and writes the C++ table of its bindings (fluid/shader_bindings.h) that the plan's passes are
// made from, so that a pass's bindings are what its shader declares, never written by hand.
//
//   fluid_shader_bindings OUT.cpp STEM=VULKAN.spv,D3D11.spv ...
//
// VULKAN.spv is the module the Vulkan backend runs (a register of any class N is binding N); the
// same source compiled with FLUID_D3D11 gives, by variable name, each read-write buffer's
// Direct3D 11 UAV register (FLUID_UAV(slot, reg), common.hlsli). Every binding is held to the
// resource table (fluid/resources.def): a slot that no resource or role has, or a declaration of
// another kind or format than the table's, stops the build with a message naming the shader and
// the slot.
#include "fluid/plan.h"
#include "spirv_module.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using namespace fluid;

std::vector<std::uint32_t> read_words(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() % 4 != 0) throw std::runtime_error(path + " is not a whole number of SPIR-V words");
  std::vector<std::uint32_t> words(bytes.size() / 4);
  std::memcpy(words.data(), bytes.data(), bytes.size());
  return words;
}

const char* shader_id_name(const std::string& stem) {
#define FLUID_SHADER(id, s, file, defines) \
  if (stem == #s) return #id;
#include "fluid/shaders.def"
#undef FLUID_SHADER
  throw std::runtime_error("shader '" + stem + "' is not in fluid/shaders.def");
}

std::set<std::uint32_t> role_slots() {
  return {
#define FLUID_SLOT_ROLE(name, slot) slot,
#include "fluid/resources.def"
  };
}

const char* kind_words(ResourceKind k) {
  switch (k) {
    case ResourceKind::Storage: return "a structured buffer (StructuredBuffer / RWStructuredBuffer)";
    case ResourceKind::Typed: return "a typed buffer (Buffer<T> / RWBuffer<T>)";
    case ResourceKind::Uniform: return "the parameter block (cbuffer)";
    case ResourceKind::Texture2D: return "a 2D texture (Texture2D)";
    case ResourceKind::Sampler: return "a sampler (SamplerState)";
  }
  return "?";
}

const char* format_enum(TexelFormat f) {
  switch (f) {
    case TexelFormat::None: return "None";
    case TexelFormat::R32Float: return "R32Float";
    case TexelFormat::R32G32B32A32Float: return "R32G32B32A32Float";
    case TexelFormat::R32Uint: return "R32Uint";
    case TexelFormat::R32G32B32A32Uint: return "R32G32B32A32Uint";
  }
  return "None";
}

const char* access_enum(Access a) {
  switch (a) {
    case Access::Uniform: return "Uniform";
    case Access::Read: return "Read";
    case Access::ReadWrite: return "ReadWrite";
    case Access::Sampled: return "Sampled";
  }
  return "Read";
}

struct Reflected {
  std::string stem;
  std::uint32_t group_size = 0;
  std::vector<Binding> bindings;  // buffer unset: the plan resolves the slot (and a role) to a resource
};

// One shader's bindings, held to the resource table.
Reflected reflect(const std::string& stem, const std::string& vk_path, const std::string& d3d_path) {
  const vk::SpirvModule m = vk::inspect_spirv(read_words(vk_path));
  const vk::SpirvModule d3d = vk::inspect_spirv(read_words(d3d_path));
  const std::set<std::uint32_t> roles = role_slots();
  Reflected r{stem, m.local_size, {}};
  const auto fail = [&](std::uint32_t slot, const std::string& what) {
    throw std::runtime_error("shader '" + stem + "' (" + vk_path + "), slot " + std::to_string(slot) + ": " + what);
  };
  if (!m.unused_aliases.empty()) fail(*m.unused_aliases.begin(), "declared twice");
  for (const std::uint32_t slot : m.order) {
    const Access access = m.bindings.at(slot);
    const bool typed = m.texel_buffers.count(slot) > 0;
    const ResourceKind declared = access == Access::Uniform ? ResourceKind::Uniform
                                  : m.images.count(slot)    ? ResourceKind::Texture2D
                                  : m.samplers.count(slot)  ? ResourceKind::Sampler
                                  : typed                   ? ResourceKind::Typed
                                                            : ResourceKind::Storage;
    Binding b{slot, ResourceId::Params, access};
    if (typed) b.format = m.texel_buffers.at(slot);
    if (roles.count(slot)) {
      if (declared != ResourceKind::Storage && declared != ResourceKind::Typed)
        fail(slot,
             std::string("a role slot of the prefix sums holds buffers, the shader declares ") + kind_words(declared));
    } else {
      ResourceId id = ResourceId::Params;
      try {
        id = resource_at_slot(slot);
      } catch (const std::logic_error&) {
        fail(slot, "no resource or role of fluid/resources.def has this slot");
      }
      const ResourceSpec& spec = resource_spec(id);
      if (spec.kind != declared)
        fail(slot, std::string("resource '") + spec.name + "' is " + kind_words(spec.kind) +
                       " in fluid/resources.def; the shader declares " + kind_words(declared));
      // A typed view in another format than the buffer's (a pass that loads and stores it in
      // place at feature level 11_0 views it as R32_FLOAT) must tile its elements.
      if (typed && b.format != spec.format) {
        const std::uint32_t t = texel_bytes(b.format);
        if (t == 0 || spec.element_size % t != 0)
          fail(slot, std::string("resource '") + spec.name + "' holds " + format_name(spec.format) +
                         " texels; the shader views it as " + format_name(b.format) +
                         ", which its elements are not a whole number of");
      } else if (typed) {
        b.format = TexelFormat::None;  // the buffer's own
      }
      if (spec.kind == ResourceKind::Texture2D && access != Access::Sampled) fail(slot, "a texture is only sampled");
    }
    switch (access) {
      case Access::Uniform: b.reg = 0; break;
      case Access::Read: b.reg = slot; break;
      case Access::Sampled: b.reg = m.samplers.count(slot) ? slot - FLUID_SAMPLER_SLOT_BASE : slot; break;
      case Access::ReadWrite: {
        const auto name = m.names.find(slot);
        if (name == m.names.end() || !d3d.slot_of.count(name->second))
          fail(slot, "its read-write buffer has no name that the Direct3D 11 compile (FLUID_D3D11) also declares");
        b.reg = d3d.slot_of.at(name->second);
        if (b.reg >= kMaxUavRegisters)
          fail(slot, "Direct3D 11 UAV register u" + std::to_string(b.reg) + "; feature level 11_0 has u0-u7");
        break;
      }
    }
    r.bindings.push_back(b);
  }
  // By slot (the parameters first), the order assign_registers numbers the read-write buffers
  // in: their UAV registers must be u0, u1, ... in slot order (FLUID_UAV(slot, reg), common.hlsli).
  std::sort(r.bindings.begin(), r.bindings.end(), [](const Binding& a, const Binding& b) { return a.slot < b.slot; });
  std::uint32_t next = 0;
  for (const Binding& b : r.bindings)
    if (b.access == Access::ReadWrite && b.reg != next++)
      fail(b.slot, "Direct3D 11 UAV register u" + std::to_string(b.reg) +
                       ": a shader's read-write buffers are u0, u1, ... in the order of their slots, this one u" +
                       std::to_string(next - 1) + " (FLUID_UAV(slot, reg), common.hlsli)");
  return r;
}

std::string generate(const std::vector<Reflected>& shaders) {
  std::ostringstream o;
  o << "// Generated by tools/shader_bindings from the compiled shaders: each shader's bindings\n"
       "// (fluid/shader_bindings.h). Do not edit.\n"
       "#include \"fluid/shader_bindings.h\"\n\nnamespace fluid {\nnamespace {\n";
  for (const Reflected& r : shaders) {
    o << "const ShaderBinding k_" << r.stem << "[] = {\n";
    for (const Binding& b : r.bindings)
      o << "    {" << b.slot << ", Access::" << access_enum(b.access) << ", TexelFormat::" << format_enum(b.format)
        << ", " << b.reg << "},\n";
    if (r.bindings.empty()) o << "    {0, Access::Uniform, TexelFormat::None, 0},  // (none: an empty array)\n";
    o << "};\n";
  }
  o << "}  // namespace\n\nShaderInterface shader_interface(ShaderId id) {\n  switch (id) {\n";
  for (const Reflected& r : shaders)
    o << "    case ShaderId::" << shader_id_name(r.stem) << ": return {" << r.group_size << ", "
      << (r.bindings.empty() ? std::string("{}") : "k_" + r.stem) << "};\n";
  o << "    default: break;\n  }\n  return {0, {}};  // not reflected: a graphics stage of the drawn route\n}\n\n"
       "}  // namespace fluid\n";
  return o.str();
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc < 3) throw std::runtime_error("usage: fluid_shader_bindings OUT.cpp STEM=VULKAN.spv,D3D11.spv ...");
    std::vector<Reflected> shaders;
    for (int i = 2; i < argc; ++i) {
      const std::string arg = argv[i];
      const auto eq = arg.find('='), comma = arg.find(',', eq == std::string::npos ? 0 : eq);
      if (eq == std::string::npos || comma == std::string::npos) throw std::runtime_error("cannot read '" + arg + "'");
      shaders.push_back(reflect(arg.substr(0, eq), arg.substr(eq + 1, comma - eq - 1), arg.substr(comma + 1)));
    }
    std::ofstream out(argv[1], std::ios::binary);
    out << generate(shaders);
    if (!out) throw std::runtime_error(std::string("cannot write ") + argv[1]);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "fluid_shader_bindings: " << e.what() << "\n";
    return 1;
  }
}
