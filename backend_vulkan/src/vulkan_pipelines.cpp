// vulkan_pipelines.cpp - the Vulkan backend's descriptors and compute pipelines, one per lowered
// pass, and the check that every embedded module is the one its pass's bindings were read from.
#include "vulkan_backend_impl.h"
#include "fluid/shader_bindings.h"
#include "fluid/vulkan_helpers.h"

namespace fluid {

// The descriptor type of a binding follows its resource's kind: the parameter block, a storage
// buffer, a typed buffer's texel view (uniform read, storage written), a sampled image (a texture, with its sampler
// bound separately) or a sampler.
VkDescriptorType VulkanBackend::Impl::descriptor_type(const Binding& b) const {
  switch (plan.buffer(b.buffer).kind) {
    case ResourceKind::Typed:
      return b.access == Access::Read ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER
                                      : VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER;
    case ResourceKind::Uniform: return VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    case ResourceKind::Storage: return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    case ResourceKind::Texture2D: return VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE;
    case ResourceKind::Sampler: return VK_DESCRIPTOR_TYPE_SAMPLER;
  }
  throw std::logic_error("unknown resource kind");
}

void VulkanBackend::Impl::write_descriptor(VkDescriptorSet set, const Binding& b) {
  const auto i = static_cast<std::size_t>(b.buffer);
  const VkDescriptorBufferInfo info{buffers[i].buffer, 0, VK_WHOLE_SIZE};
  const VkDescriptorImageInfo image_info{samplers[i], textures[i].view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  w.dstSet = set;
  w.dstBinding = b.slot;
  w.descriptorCount = 1;
  w.descriptorType = descriptor_type(b);
  VkBufferView view = VK_NULL_HANDLE;
  if (w.descriptorType == VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE || w.descriptorType == VK_DESCRIPTOR_TYPE_SAMPLER)
    w.pImageInfo = &image_info;
  else if (w.descriptorType == VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER ||
           w.descriptorType == VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER) {
    view = view_of(b);
    w.pTexelBufferView = &view;
  } else w.pBufferInfo = &info;
  vkUpdateDescriptorSets(device, 1, &w, 0, nullptr);
}

// A typed buffer's view in the binding's format, made the first time it is bound (and again
// after a resize, which destroys the buffer's views with it).
VkBufferView VulkanBackend::Impl::view_of(const Binding& b) {
  const BufferDesc& d = plan.buffer(b.buffer);
  const TexelFormat f = view_format(b, d);
  Buffer& x = buf(b.buffer);
  VkBufferView& v = x.views.at(static_cast<std::size_t>(f));
  if (v) return v;
  VkBufferViewCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
  ci.buffer = x.buffer;
  ci.format = vk_format(f);
  ci.offset = 0;
  ci.range = VK_WHOLE_SIZE;
  VK_CHECK(vkCreateBufferView(device, &ci, alloc, &v));
  return v;
}

// Every compute pass runs the one HLSL source of shaders_hlsl/; the geometry-shader route's
// stages are GLSL (shaders_glsl/), since its transform-feedback capture needs Xfb decorations
// that Shader Model 5 HLSL cannot say and glslang's HLSL front end never emits.
bool VulkanBackend::Impl::geometry_route_stage(ShaderId id) {
  return id == ShaderId::SurfacePoints || id == ShaderId::SurfaceGeometry || id == ShaderId::SurfaceShade;
}

std::span<const std::uint32_t> VulkanBackend::Impl::spirv_of(ShaderId id) {
  return geometry_route_stage(id) ? glsl_spirv(id) : hlsl_spirv(id);
}

// Every pass binds what its shader declares by construction (build_plan's bindings are read
// from the compiled shaders, fluid/shader_bindings.h); what remains to hold is that the embedded
// module is the one reflected: its group size.
void VulkanBackend::Impl::check_modules() const {
  for (const PassDesc& pass : lowered) {
    const std::uint32_t reflected = shader_interface(pass.shader).group_size;
    if (reflected != 0 && reflected != pass.group_size)
      throw std::logic_error(std::string("pass '") + pass.name + "': its shader '" + shader_stem(pass.shader) +
                             "' was reflected with groups of " + std::to_string(reflected));
  }
}

VkShaderModule VulkanBackend::Impl::module_for(ShaderId id) {
  modules.push_back(vk::create_shader_module(vk::device_of(*context), spirv_of(id)));
  return modules.back();
}

void VulkanBackend::Impl::create_pipelines() {
  std::array<VkDescriptorPoolSize, 6> sizes{{{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 0},
                                             {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 0},
                                             {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 0},
                                             {VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, 0},
                                             {VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE, 0},
                                             {VK_DESCRIPTOR_TYPE_SAMPLER, 0}}};
  const auto count = [&](const Binding& b) {
    for (auto& size : sizes)
      if (size.type == descriptor_type(b)) size.descriptorCount += 1;
  };
  for (const auto& pass : lowered)
    for (const auto& b : pass.bindings) count(b);
  for (const auto& b : plan.surface_geometry.bindings) count(b);
  for (auto& size : sizes) size.descriptorCount = std::max(1u, size.descriptorCount);
  VkDescriptorPoolCreateInfo pci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pci.maxSets = static_cast<std::uint32_t>(lowered.size() + 1);
  pci.poolSizeCount = static_cast<std::uint32_t>(sizes.size());
  pci.pPoolSizes = sizes.data();
  VK_CHECK(vkCreateDescriptorPool(device, &pci, alloc, &descriptor_pool));

  for (const auto& pass : lowered) {
    Pipeline p;
    std::vector<VkDescriptorSetLayoutBinding> lb;
    for (const auto& b : pass.bindings)
      lb.push_back({b.slot, descriptor_type(b), 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr});
    VkDescriptorSetLayoutCreateInfo lci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    lci.bindingCount = static_cast<std::uint32_t>(lb.size());
    lci.pBindings = lb.data();
    VK_CHECK(vkCreateDescriptorSetLayout(device, &lci, alloc, &p.set_layout));
    VkPipelineLayoutCreateInfo plci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    plci.setLayoutCount = 1;
    plci.pSetLayouts = &p.set_layout;
    VK_CHECK(vkCreatePipelineLayout(device, &plci, alloc, &p.layout));

    VkComputePipelineCreateInfo cci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    cci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    cci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    cci.stage.module = module_for(pass.shader);
    cci.stage.pName = "main";
    cci.layout = p.layout;
    VK_CHECK(vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &cci, alloc, &p.pipeline));

    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = descriptor_pool;
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &p.set_layout;
    VK_CHECK(vkAllocateDescriptorSets(device, &ai, &p.set));
    for (const auto& b : pass.bindings) write_descriptor(p.set, b);
    pipelines.push_back(p);
  }
}

}  // namespace fluid
