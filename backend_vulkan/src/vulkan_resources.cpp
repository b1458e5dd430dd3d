// vulkan_resources.cpp - the Vulkan backend's resources: memory, buffers, textures and samplers
// made from the plan's resource list, a buffer grown, and the transfers to and from them.
#include "vulkan_backend_impl.h"

#include <cstring>

namespace fluid {

VkFormat VulkanBackend::Impl::vk_format(TexelFormat f) {
  switch (f) {
    case TexelFormat::R32Float: return VK_FORMAT_R32_SFLOAT;
    case TexelFormat::R32G32B32A32Float: return VK_FORMAT_R32G32B32A32_SFLOAT;
    case TexelFormat::R32Uint: return VK_FORMAT_R32_UINT;
    case TexelFormat::R32G32B32A32Uint: return VK_FORMAT_R32G32B32A32_UINT;
    case TexelFormat::None: break;
  }
  throw std::logic_error("a texture or typed buffer without a texel format");
}

const char* VulkanBackend::Impl::vk_format_name(VkFormat f) {
  return f == VK_FORMAT_R32_SFLOAT            ? "VK_FORMAT_R32_SFLOAT"
         : f == VK_FORMAT_R32G32B32A32_SFLOAT ? "VK_FORMAT_R32G32B32A32_SFLOAT"
                                              : "?";
}

std::uint32_t VulkanBackend::Impl::memory_type(std::uint32_t bits, VkMemoryPropertyFlags want) const {
  return vk::memory_type(mem_props, bits, want);
}

// Memory for a buffer or an image; running out of it (or past options.memory_budget, which
// fails as the device's own out-of-memory would) is the scene being too large.
VkDeviceMemory VulkanBackend::Impl::allocate(const VkMemoryRequirements& req, VkMemoryPropertyFlags want,
                                             const std::string& what) {
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = memory_type(req.memoryTypeBits, want);
  VkDeviceMemory memory = VK_NULL_HANDLE;
  const bool over_budget = options.memory_budget && memory_live + req.size > *options.memory_budget;
  const VkResult r = over_budget ? VK_ERROR_OUT_OF_DEVICE_MEMORY : vkAllocateMemory(device, &ai, alloc, &memory);
  if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY)
    throw DeviceCapacityError(
        "scene too large for the device: " + what + ": allocating " + std::to_string(req.size) + " bytes failed with " +
        vk::result_name(r) + " (" + std::to_string(memory_live) + " bytes held already" +
        (over_budget
             ? ", of the memory budget's " + std::to_string(*options.memory_budget) + " (VulkanOptions::memory_budget)"
             : std::string()) +
        ")");
  VK_CHECK(r);
  allocations[memory] = req.size;
  memory_live += req.size;
  return memory;
}

void VulkanBackend::Impl::forget_memory(VkDeviceMemory m) {
  if (const auto it = allocations.find(m); m && it != allocations.end()) {
    memory_live -= it->second;
    allocations.erase(it);
  }
}

void VulkanBackend::Impl::free_memory(VkDeviceMemory m) {
  if (!m) return;
  forget_memory(m);
  vkFreeMemory(device, m, alloc);
}

VulkanBackend::Impl::Buffer VulkanBackend::Impl::make_buffer(VkDeviceSize size, VkBufferUsageFlags usage,
                                                             bool host_visible, const std::string& what) {
  Buffer b;
  b.size = std::max<VkDeviceSize>(size, 4);
  VkBufferCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  ci.size = b.size;
  ci.usage = usage;
  ci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VK_CHECK(vkCreateBuffer(device, &ci, alloc, &b.buffer));
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device, b.buffer, &req);
  try {  // the buffer is not yet its owner's: released here on a throw
    b.memory = allocate(req,
                        host_visible ? (VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT)
                                     : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT,
                        what);
    VK_CHECK(vkBindBufferMemory(device, b.buffer, b.memory, 0));
    if (host_visible) VK_CHECK(vkMapMemory(device, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped));
  } catch (...) {
    destroy(b);
    throw;
  }
  return b;
}

void VulkanBackend::Impl::destroy(Buffer& b) {
  for (VkBufferView v : b.views)
    if (v) vkDestroyBufferView(device, v, alloc);
  if (b.buffer) vkDestroyBuffer(device, b.buffer, alloc);
  free_memory(b.memory);
  b = {};
}

// A device-local, optimally tiled 2D image of one mip level, with a view of it, made in place:
// on a throw, what was made is already the owner's to release (destroy(Texture&)).
void VulkanBackend::Impl::make_image(Texture& img, VkFormat format, std::uint32_t width, std::uint32_t height,
                                     VkImageUsageFlags usage, VkImageAspectFlags aspect, const std::string& what) {
  VkImageCreateInfo ici{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ici.imageType = VK_IMAGE_TYPE_2D;
  ici.format = format;
  ici.extent = {width, height, 1};
  ici.mipLevels = 1, ici.arrayLayers = 1;
  ici.samples = VK_SAMPLE_COUNT_1_BIT;
  ici.tiling = VK_IMAGE_TILING_OPTIMAL;
  ici.usage = usage;
  ici.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ici.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VK_CHECK(vkCreateImage(device, &ici, alloc, &img.image));
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(device, img.image, &req);
  img.memory = allocate(req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, what);
  VK_CHECK(vkBindImageMemory(device, img.image, img.memory, 0));
  VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vci.image = img.image;
  vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vci.format = format;
  vci.subresourceRange = {aspect, 0, 1, 0, 1};
  VK_CHECK(vkCreateImageView(device, &vci, alloc, &img.view));
}

// A texture: sampled, and copied to (uploads) and from (read_buffer). Its contents come with
// set_state, which leaves it in SHADER_READ_ONLY_OPTIMAL.
void VulkanBackend::Impl::make_texture(Texture& img, const BufferDesc& d) {
  make_image(img, vk_format(d.format), d.width, d.height,
             VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
             VK_IMAGE_ASPECT_COLOR_BIT, "texture '" + d.name + "'");
}

void VulkanBackend::Impl::destroy(Texture& img) {
  forget_memory(img.memory);
  img.destroy(vk::device_of(*context));  // (frees its memory)
}

// ResourceKind::Sampler: point filtering, clamp-to-edge, LOD 0 only, normalised coordinates.
VkSampler VulkanBackend::Impl::make_sampler() {
  VkSamplerCreateInfo sci{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  sci.magFilter = VK_FILTER_NEAREST;
  sci.minFilter = VK_FILTER_NEAREST;
  sci.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  sci.addressModeU = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  sci.addressModeV = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  sci.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  sci.minLod = 0.0f;
  sci.maxLod = 0.0f;
  sci.unnormalizedCoordinates = VK_FALSE;
  VkSampler smp = VK_NULL_HANDLE;
  VK_CHECK(vkCreateSampler(device, &sci, alloc, &smp));
  return smp;
}

void VulkanBackend::Impl::create_buffers() {
  VkDeviceSize largest = 0;
  for (const auto& d : plan.buffers) {
    const auto i = static_cast<std::size_t>(d.id);
    switch (d.kind) {
      case ResourceKind::Storage:
      case ResourceKind::Typed:
      case ResourceKind::Uniform:
        buffers[i] = make_buffer(d.bytes(), usage_of(d), false, "buffer '" + d.name + "'");
        break;
      case ResourceKind::Texture2D: make_texture(textures[i], d); break;
      case ResourceKind::Sampler: samplers[i] = make_sampler(); break;
    }
    largest = std::max<VkDeviceSize>(largest, d.bytes());
  }
  staging = make_buffer(largest, VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, true,
                        "the staging buffer");
  step_out = make_buffer(sizeof(gpu::StepState) + sizeof(gpu::SolveState), VK_BUFFER_USAGE_TRANSFER_DST_BIT, true,
                         "the step's readback buffer");
}

VkBufferUsageFlags VulkanBackend::Impl::usage_of(const BufferDesc& d) {
  // The particles and the surface mesh are also drawn from where they are (surface_on_device).
  const VkBufferUsageFlags drawn = d.id == ResourceId::Particles || d.id == ResourceId::Vertices
                                       ? VK_BUFFER_USAGE_VERTEX_BUFFER_BIT
                                   : d.id == ResourceId::Indices ? VK_BUFFER_USAGE_INDEX_BUFFER_BIT
                                                                 : 0;
  const VkBufferUsageFlags kind =
      d.kind == ResourceKind::Uniform ? VkBufferUsageFlags{VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT}
      : d.kind == ResourceKind::Typed
          ? VkBufferUsageFlags{VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT}
          : VkBufferUsageFlags{VK_BUFFER_USAGE_STORAGE_BUFFER_BIT};
  return kind | (d.indirect ? VkBufferUsageFlags{VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT} : VkBufferUsageFlags{0}) | drawn |
         VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
}

// A buffer made larger (its contents are lost), and every descriptor that named it rewritten.
// Only for buffers that the prerecorded step does not use.
void VulkanBackend::Impl::resize_buffer(ResourceId id, std::uint64_t count) {
  BufferDesc d = plan.buffer(id);
  VK_CHECK(vkDeviceWaitIdle(device));
  destroy(buf(id));
  d.count = count;
  buf(id) = make_buffer(d.bytes(), usage_of(d), false, "buffer '" + d.name + "'");
  if (staging.size < d.bytes()) {
    destroy(staging);
    staging = make_buffer(d.bytes(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, true,
                          "the staging buffer");
  }
  for (std::size_t i = 0; i < lowered.size(); ++i)
    for (const auto& b : lowered[i].bindings)
      if (b.buffer == id) write_descriptor(pipelines[i].set, b);
}

void VulkanBackend::Impl::upload(ResourceId id, const std::vector<std::byte>& bytes, VkDeviceSize offset) {
  if (bytes.empty()) return;  // also a sampler: nothing to upload
  if (plan.buffer(id).kind == ResourceKind::Texture2D) {
    upload_texture(id, bytes);
    return;
  }
  std::memcpy(staging.mapped, bytes.data(), bytes.size());
  run_once([&](VkCommandBuffer cmd) {
    VkBufferCopy region{0, offset, bytes.size()};
    vkCmdCopyBuffer(cmd, staging.buffer, buf(id).buffer, 1, &region);
    // Visible to the passes and to a later readback copy alike.
    compute_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                    VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                    VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_UNIFORM_READ_BIT |
                        VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT);
  });
}

std::vector<std::byte> VulkanBackend::Impl::download(ResourceId id, std::optional<VkDeviceSize> bytes) {
  const VkDeviceSize held = mesh.held(plan, id).bytes();
  const VkDeviceSize size = std::min<VkDeviceSize>(bytes.value_or(held), held);
  std::vector<std::byte> out(size);
  if (size == 0) return out;  // also a sampler: no contents
  if (plan.buffer(id).kind == ResourceKind::Texture2D) {
    download_texture(id);
    std::memcpy(out.data(), staging.mapped, size);
    return out;
  }
  run_once([&](VkCommandBuffer cmd) {
    compute_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                    VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                    VK_ACCESS_TRANSFER_READ_BIT);
    VkBufferCopy region{0, 0, size};
    vkCmdCopyBuffer(cmd, buf(id).buffer, staging.buffer, 1, &region);
    compute_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                    VK_ACCESS_HOST_READ_BIT);
  });
  std::memcpy(out.data(), staging.mapped, size);
  return out;
}

// A texture's layout change, with the dependency on the work before it.
void VulkanBackend::Impl::image_barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                                        VkPipelineStageFlags src, VkAccessFlags src_access, VkPipelineStageFlags dst,
                                        VkAccessFlags dst_access) {
  const VkImageMemoryBarrier ib = vk::layout_barrier(image, from, to, src_access, dst_access);
  vkCmdPipelineBarrier(cmd, src, dst, 0, 0, nullptr, 0, nullptr, 1, &ib);
}

// The whole texture, rows tightly packed in the staging buffer (texel (x, y) at x + width y).
VkBufferImageCopy VulkanBackend::Impl::texture_region(ResourceId id) const {
  const BufferDesc& d = plan.buffer(id);
  VkBufferImageCopy region{};
  region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.imageExtent = {d.width, d.height, 1};
  return region;
}

// The texels from the staging buffer; the image's old contents are discarded (UNDEFINED), and
// it is left SHADER_READ_ONLY_OPTIMAL for the passes.
void VulkanBackend::Impl::upload_texture(ResourceId id, const std::vector<std::byte>& bytes) {
  if (bytes.size() != plan.buffer(id).bytes())
    throw std::logic_error("upload of " + std::to_string(bytes.size()) + " bytes into texture " + plan.buffer(id).name +
                           " of " + std::to_string(plan.buffer(id).bytes()));
  std::memcpy(staging.mapped, bytes.data(), bytes.size());
  const VkImage image = textures[static_cast<std::size_t>(id)].image;
  run_once([&](VkCommandBuffer cmd) {
    image_barrier(cmd, image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                  VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
    const VkBufferImageCopy region = texture_region(id);
    vkCmdCopyBufferToImage(cmd, staging.buffer, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    image_barrier(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                  VK_ACCESS_SHADER_READ_BIT);
  });
}

// The texels into the staging buffer (read_buffer of a texture: the bytes that were uploaded).
void VulkanBackend::Impl::download_texture(ResourceId id) {
  const VkImage image = textures[static_cast<std::size_t>(id)].image;
  run_once([&](VkCommandBuffer cmd) {
    image_barrier(cmd, image, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                  VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    const VkBufferImageCopy region = texture_region(id);
    vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, staging.buffer, 1, &region);
    image_barrier(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, 0, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
    compute_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                    VK_ACCESS_HOST_READ_BIT);
  });
}

}  // namespace fluid
