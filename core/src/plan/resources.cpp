// resources.cpp - the resource table (fluid/resources.def) and the names of the plan's enums:
// what the build-time shader reflection (tools/) needs of the core, without the rest of it.
#include "fluid/plan.h"

#include <iterator>
#include <stdexcept>
#include <string>

namespace fluid {

const char* shader_stem(ShaderId id) {
  switch (id) {
#define FLUID_SHADER(id, stem, file, defines) \
  case ShaderId::id:                          \
    return #stem;
#include "fluid/shaders.def"
#undef FLUID_SHADER
  }
  throw std::logic_error("shader_stem: unknown shader id");
}

const char* format_name(TexelFormat f) {
  switch (f) {
    case TexelFormat::None: return "none";
    case TexelFormat::R32Float: return "R32_FLOAT";
    case TexelFormat::R32G32B32A32Float: return "R32G32B32A32_FLOAT";
    case TexelFormat::R32Uint: return "R32_UINT";
    case TexelFormat::R32G32B32A32Uint: return "R32G32B32A32_UINT";
  }
  throw std::logic_error("format_name: unknown texel format");
}

std::uint32_t texel_bytes(TexelFormat f) {
  switch (f) {
    case TexelFormat::None: return 0;
    case TexelFormat::R32Float: return 4;
    case TexelFormat::R32G32B32A32Float: return 16;
    case TexelFormat::R32Uint: return 4;
    case TexelFormat::R32G32B32A32Uint: return 16;
  }
  throw std::logic_error("texel_bytes: unknown texel format");
}

const char* resource_kind_name(ResourceKind k) {
  switch (k) {
    case ResourceKind::Storage: return "buffer";
    case ResourceKind::Uniform: return "uniform";
    case ResourceKind::Texture2D: return "texture 2D";
    case ResourceKind::Sampler: return "sampler";
    case ResourceKind::Typed: return "typed buffer";
  }
  throw std::logic_error("resource_kind_name: unknown resource kind");
}

namespace {
constexpr ResourceSpec kResources[] = {
#define FLUID_RESOURCE(id, name, slot, kind, format, element, count, part, host, checkpoint) \
  {ResourceId::id,                                                                           \
   #name,                                                                                    \
   slot,                                                                                     \
   ResourceKind::kind,                                                                       \
   TexelFormat::format,                                                                      \
   element,                                                                                  \
   ResourceCount::count,                                                                     \
   ResourcePart::part,                                                                       \
   HostArray::host,                                                                          \
   checkpoint != 0},
#include "fluid/resources.def"
};
static_assert(std::size(kResources) == kResourceIdCount);
constexpr bool table_in_enum_order() {
  for (std::size_t i = 0; i < std::size(kResources); ++i)
    if (static_cast<std::size_t>(kResources[i].id) != i) return false;
  return true;
}
static_assert(table_in_enum_order());
}  // namespace

const ResourceSpec& resource_spec(ResourceId id) { return kResources[static_cast<std::size_t>(id)]; }
std::span<const ResourceSpec> resource_table() { return kResources; }

ResourceId resource_at_slot(std::uint32_t slot) {
  for (const ResourceSpec& r : kResources)
    if (r.slot == slot) return r.id;
  throw std::logic_error("no resource of the table (resources.def) is at slot " + std::to_string(slot));
}

std::uint64_t BufferDesc::texels(TexelFormat f) const {
  const std::uint32_t t = texel_bytes(f == TexelFormat::None ? format : f);
  return t == 0 ? 0 : bytes() / t;
}

TexelFormat view_format(const Binding& b, const BufferDesc& d) {
  return b.format == TexelFormat::None ? d.format : b.format;
}

}  // namespace fluid
