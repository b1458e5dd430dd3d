// vulkan_backend.cpp - lowering of a Plan to Vulkan compute.
//
// Resources come from the plan's resource list (buffers; the terrain's maps as sampled images
// and their sampler), pipelines and descriptor sets from its pass list; nothing here knows the
// method. The step's command buffer is recorded once and resubmitted:
// per pass, a timestamp, the dispatch, a timestamp, and one compute-to-compute memory barrier.
#include "fluid/vulkan_backend.h"

#include "fluid/layout.h"
#include <glm/mat4x4.hpp>
#include "fluid/shader_bindings.h"
#include "vk_check.h"
#include "vk_instance.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <bit>
#include <cstring>
#include <mutex>
#include <optional>

namespace fluid {

namespace {

const char* device_type_name(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
    default: return "other";
  }
}

struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize size = 0;
  void* mapped = nullptr;
  // A ResourceKind::Typed buffer's views, by TexelFormat, made when a binding first needs one.
  std::array<VkBufferView, kTexelFormatCount> views{};
};

// A ResourceKind::Texture2D: an optimally tiled image, only sampled (and copied to and from), in
// VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL between transfers.
struct Texture {
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
};

VkFormat vk_format(TexelFormat f) {
  switch (f) {
    case TexelFormat::R32Float: return VK_FORMAT_R32_SFLOAT;
    case TexelFormat::R32G32B32A32Float: return VK_FORMAT_R32G32B32A32_SFLOAT;
    case TexelFormat::R32Uint: return VK_FORMAT_R32_UINT;
    case TexelFormat::R32G32B32A32Uint: return VK_FORMAT_R32G32B32A32_UINT;
    case TexelFormat::None: break;
  }
  throw std::logic_error("a texture or typed buffer without a texel format");
}

const char* vk_format_name(VkFormat f) {
  return f == VK_FORMAT_R32_SFLOAT            ? "VK_FORMAT_R32_SFLOAT"
         : f == VK_FORMAT_R32G32B32A32_SFLOAT ? "VK_FORMAT_R32G32B32A32_SFLOAT"
                                              : "?";
}

struct Pipeline {
  VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline pipeline = VK_NULL_HANDLE;
  VkDescriptorSet set = VK_NULL_HANDLE;
};

}  // namespace

struct VulkanBackend::Impl {
  // The GpuBackend's plan, lowered passes and timings (gpu_backend.h), which this device lowers.
  Plan& plan;
  const std::vector<PassDesc>& lowered;
  std::vector<PassTiming>& timings;  // and the geometry-shader draw's last, when it is there
  const std::size_t n_step_passes;
  VulkanOptions options;

  // The device this backend runs on (options.context, or one of its own); declared first, so
  // that it outlives everything below made on it.
  std::shared_ptr<VulkanContext> context;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties props{};
  VkPhysicalDeviceMemoryProperties mem_props{};
  std::uint32_t queue_family = 0;
  std::uint32_t timestamp_bits = 0;
  VkDevice device = VK_NULL_HANDLE;
  const VkAllocationCallbacks* alloc = nullptr;  // the context's (a host's device: its allocator)
  VkQueue queue = VK_NULL_HANDLE;
  VkCommandPool pool = VK_NULL_HANDLE;
  VkCommandBuffer step_cmd = VK_NULL_HANDLE;
  VkCommandBuffer once_cmd = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  VkQueryPool queries = VK_NULL_HANDLE;
  VkDescriptorPool descriptor_pool = VK_NULL_HANDLE;

  std::array<Buffer, kBufferIdCount> buffers{};      // the plan's buffers
  std::array<Texture, kBufferIdCount> textures{};    // its textures
  std::array<VkSampler, kBufferIdCount> samplers{};  // its samplers
  Buffer staging;                                    // host-visible, as large as the largest buffer or texture
  Buffer step_out;  // host-visible copy of the step scalars, written at the end of each step
  std::vector<VkShaderModule> modules;
  // The step's passes, then the surface passes (if any): pipelines and timings are indexed alike.
  std::vector<Pipeline> pipelines;  // one per pass

  // The geometry-shader route (Plan::surface_geometry), where the device has geometry shaders
  // and transform feedback.
  bool gs_supported = false;
  std::string gs_missing;  // why not
  Pipeline gs;
  VkRenderPass gs_pass = VK_NULL_HANDLE;
  VkFramebuffer gs_framebuffer = VK_NULL_HANDLE;
  VkQueryPool xfb_query = VK_NULL_HANDLE;
  Buffer xfb;  // captured SurfaceVertex, 3 per triangle
  // The route drawn: colour and depth, the same geometry stage rasterised and shaded.
  VkRenderPass draw_pass = VK_NULL_HANDLE;
  VkPipeline draw_pipeline = VK_NULL_HANDLE;
  std::uint64_t xfb_vertices = 0;

  Impl(Plan& p, const std::vector<PassDesc>& passes, std::vector<PassTiming>& t, std::size_t n_step,
       const VulkanOptions& o)
      : plan(p), lowered(passes), timings(t), n_step_passes(n_step), options(o) {
    try {
      take_device();
      check_capacity();
      create_device();
      create_buffers();
      check_modules();
      create_pipelines();
      if (gs_supported) create_geometry_pipeline();
      record_step();
    } catch (...) {
      release();  // a throwing constructor runs no destructor
      throw;
    }
  }

  ~Impl() { release(); }

  void release() {
    if (device) {
      // After a timeout or a lost device, waiting for idle could block for ever.
      if (!context->lost()) vkDeviceWaitIdle(device);
      for (auto& p : pipelines) {
        vkDestroyPipeline(device, p.pipeline, alloc);
        vkDestroyPipelineLayout(device, p.layout, alloc);
        vkDestroyDescriptorSetLayout(device, p.set_layout, alloc);
      }
      for (auto m : modules) vkDestroyShaderModule(device, m, alloc);
      vkDestroyPipeline(device, gs.pipeline, alloc);
      vkDestroyPipelineLayout(device, gs.layout, alloc);
      vkDestroyDescriptorSetLayout(device, gs.set_layout, alloc);
      vkDestroyFramebuffer(device, gs_framebuffer, alloc);
      vkDestroyPipeline(device, draw_pipeline, alloc);
      vkDestroyRenderPass(device, draw_pass, alloc);
      vkDestroyRenderPass(device, gs_pass, alloc);
      vkDestroyQueryPool(device, xfb_query, alloc);
      destroy(xfb);
      vkDestroyDescriptorPool(device, descriptor_pool, alloc);
      for (auto& b : buffers) destroy(b);
      for (auto& t : textures) destroy(t);
      for (auto& smp : samplers) vkDestroySampler(device, smp, alloc);
      destroy(staging);
      destroy(step_out);
      vkDestroyQueryPool(device, queries, alloc);
      vkDestroyFence(device, fence, alloc);
      vkDestroyCommandPool(device, pool, alloc);
    }
    pipelines.clear();
    modules.clear();
    device = VK_NULL_HANDLE;
  }

  // ---- instance and device ------------------------------------------------------------------

  // The shared device (vulkan_context.h): the plan's work needs only its compute queue.
  void take_device() {
    context = context_or_new(options.context, options.validation, options.device_index, "fluidsim");
    physical = context->physical_device();
    props = context->properties();
    mem_props = context->memory_properties();
    queue_family = context->queue_family();
    timestamp_bits = context->timestamp_bits();
    device = context->device();
    alloc = context->allocator();
    queue = context->queue();
    // (volk's global device functions, which this backend calls, are the context's device's.)
    volkLoadDevice(device);
  }

  // The scene must fit the device: checked against its limits before anything is allocated.
  void check_capacity() const {
    VkDeviceSize total = 0, largest = 0;
    for (const auto& b : plan.buffers) {
      largest = std::max<VkDeviceSize>(largest, b.bytes());
      total += b.bytes();
      if (b.kind == ResourceKind::Texture2D) check_texture(b);
      if (!b.is_buffer()) continue;
      const VkDeviceSize limit =
          b.kind == ResourceKind::Uniform ? props.limits.maxUniformBufferRange : props.limits.maxStorageBufferRange;
      if (b.bytes() > limit)
        throw DeviceCapacityError("scene too large for the device '" + std::string(props.deviceName) + "': buffer '" +
                                  b.name + "' needs " + std::to_string(b.bytes()) + " bytes, the device allows " +
                                  std::to_string(limit) + " per buffer (fewer particles or a coarser grid)");
      // A typed buffer's views (R32_SFLOAT and R32G32B32A32_SFLOAT texel buffers, which every
      // Vulkan device reads and writes) must fit maxTexelBufferElements.
      for (const auto& pass : lowered)
        for (const Binding& x : pass.bindings)
          if (x.buffer == b.id && b.kind == ResourceKind::Typed &&
              b.texels(view_format(x, b)) > props.limits.maxTexelBufferElements)
            throw DeviceCapacityError(
                "scene too large for the device '" + std::string(props.deviceName) + "': buffer '" + b.name +
                "' is viewed as " + std::to_string(b.texels(view_format(x, b))) + " texels, the device allows " +
                std::to_string(props.limits.maxTexelBufferElements) + " per texel buffer view (fewer particles)");
    }
    total += largest;  // the staging buffer
    VkDeviceSize heap = 0;
    for (std::uint32_t i = 0; i < mem_props.memoryHeapCount; ++i)
      if (mem_props.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
        heap = std::max(heap, mem_props.memoryHeaps[i].size);
    if (heap > 0 && total > heap)
      throw DeviceCapacityError("scene too large for the device '" + std::string(props.deviceName) + "': it needs " +
                                std::to_string(total) + " bytes of buffers, the device heap holds " +
                                std::to_string(heap));
    for (const auto& pass : lowered) {
      const std::uint64_t groups = plan.groups(pass);
      if (groups > props.limits.maxComputeWorkGroupCount[0])
        throw DeviceCapacityError("scene too large for the device: pass '" + pass.name + "' needs " +
                                  std::to_string(groups) + " work groups, the device allows " +
                                  std::to_string(props.limits.maxComputeWorkGroupCount[0]));
    }
  }

  // A texture must fit the device's 2D images, in a format it samples with optimal tiling (and
  // copies to and from, for uploads and read_buffer).
  void check_texture(const BufferDesc& b) const {
    const std::uint32_t limit = props.limits.maxImageDimension2D;
    if (b.width > limit || b.height > limit)
      throw DeviceCapacityError("scene too large for the device '" + std::string(props.deviceName) + "': texture '" +
                                b.name + "' has " + std::to_string(b.width) + " x " + std::to_string(b.height) +
                                " texels, the device allows " + std::to_string(limit) + " per axis (a coarser map)");
    const VkFormat format = vk_format(b.format);
    VkFormatProperties fp{};
    vkGetPhysicalDeviceFormatProperties(physical, format, &fp);
    const VkFormatFeatureFlags need =
        VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT | VK_FORMAT_FEATURE_TRANSFER_DST_BIT | VK_FORMAT_FEATURE_TRANSFER_SRC_BIT;
    if ((fp.optimalTilingFeatures & need) != need)
      throw VulkanError("the device '" + std::string(props.deviceName) + "' cannot sample texture '" + b.name +
                        "': format " + vk_format_name(format) + " (" + format_name(b.format) +
                        ") with optimal tiling lacks" +
                        ((fp.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT) ? "" : " SAMPLED_IMAGE") +
                        ((fp.optimalTilingFeatures & VK_FORMAT_FEATURE_TRANSFER_DST_BIT) ? "" : " TRANSFER_DST") +
                        ((fp.optimalTilingFeatures & VK_FORMAT_FEATURE_TRANSFER_SRC_BIT) ? "" : " TRANSFER_SRC"));
  }

  void create_device() {
    // The geometry-shader route needs two optional features; without them only it is missing.
    gs_supported = plan.has_surface() && context->geometry_route();
    gs_missing = context->geometry_missing();

    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = queue_family;
    VK_CHECK(vkCreateCommandPool(device, &pci, alloc, &pool));
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = pool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VK_CHECK(vkAllocateCommandBuffers(device, &ai, &step_cmd));
    VK_CHECK(vkAllocateCommandBuffers(device, &ai, &once_cmd));
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VK_CHECK(vkCreateFence(device, &fci, alloc, &fence));
    if (timestamp_bits > 0) {
      VkQueryPoolCreateInfo qci{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
      qci.queryType = VK_QUERY_TYPE_TIMESTAMP;
      qci.queryCount = static_cast<std::uint32_t>(2 * (lowered.size() + 1));
      VK_CHECK(vkCreateQueryPool(device, &qci, alloc, &queries));
    }
  }

  // ---- buffers ----------------------------------------------------------------------------------

  std::uint32_t memory_type(std::uint32_t bits, VkMemoryPropertyFlags want) const {
    return vk::memory_type(mem_props, bits, want);
  }

  // Memory for a buffer or an image; running out of it is the scene being too large.
  VkDeviceMemory allocate(const VkMemoryRequirements& req, VkMemoryPropertyFlags want) {
    VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    ai.allocationSize = req.size;
    ai.memoryTypeIndex = memory_type(req.memoryTypeBits, want);
    VkDeviceMemory memory = VK_NULL_HANDLE;
    const VkResult r = vkAllocateMemory(device, &ai, alloc, &memory);
    if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY)
      throw DeviceCapacityError("scene too large for the device: allocating " + std::to_string(req.size) +
                                " bytes failed with " + vk::result_name(r));
    VK_CHECK(r);
    return memory;
  }

  Buffer make_buffer(VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible) {
    Buffer b;
    b.size = std::max<VkDeviceSize>(size, 4);
    VkBufferCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    ci.size = b.size;
    ci.usage = usage;
    ci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VK_CHECK(vkCreateBuffer(device, &ci, alloc, &b.buffer));
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device, b.buffer, &req);
    b.memory = allocate(req, host_visible ? (VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT)
                                          : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    VK_CHECK(vkBindBufferMemory(device, b.buffer, b.memory, 0));
    if (host_visible) VK_CHECK(vkMapMemory(device, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped));
    return b;
  }

  void destroy(Buffer& b) {
    for (VkBufferView v : b.views)
      if (v) vkDestroyBufferView(device, v, alloc);
    if (b.buffer) vkDestroyBuffer(device, b.buffer, alloc);
    if (b.memory) vkFreeMemory(device, b.memory, alloc);
    b = {};
  }

  // A device-local, optimally tiled 2D image of one mip level, with a view of it, made in place:
  // on a throw, what was made is already the owner's to release (destroy(Texture&)).
  void make_image(Texture& img, VkFormat format, std::uint32_t width, std::uint32_t height, VkImageUsageFlags usage,
                  VkImageAspectFlags aspect) {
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
    img.memory = allocate(req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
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
  void make_texture(Texture& img, const BufferDesc& d) {
    make_image(img, vk_format(d.format), d.width, d.height,
               VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
               VK_IMAGE_ASPECT_COLOR_BIT);
  }

  void destroy(Texture& img) {
    if (img.view) vkDestroyImageView(device, img.view, alloc);
    if (img.image) vkDestroyImage(device, img.image, alloc);
    if (img.memory) vkFreeMemory(device, img.memory, alloc);
    img = {};
  }

  // ResourceKind::Sampler: point filtering, clamp-to-edge, LOD 0 only, normalised coordinates.
  VkSampler make_sampler() {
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

  void create_buffers() {
    VkDeviceSize largest = 0;
    for (const auto& d : plan.buffers) {
      const auto i = static_cast<std::size_t>(d.id);
      switch (d.kind) {
        case ResourceKind::Storage:
        case ResourceKind::Typed:
        case ResourceKind::Uniform: buffers[i] = make_buffer(d.bytes(), usage_of(d), false); break;
        case ResourceKind::Texture2D: make_texture(textures[i], d); break;
        case ResourceKind::Sampler: samplers[i] = make_sampler(); break;
      }
      largest = std::max<VkDeviceSize>(largest, d.bytes());
    }
    staging = make_buffer(largest, VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
    step_out = make_buffer(sizeof(gpu::StepState), VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
  }

  static VkBufferUsageFlags usage_of(const BufferDesc& d) {
    // The particles and the surface mesh are also drawn from where they are (surface_on_device).
    const VkBufferUsageFlags drawn = d.id == BufferId::Particles || d.id == BufferId::Vertices
                                         ? VK_BUFFER_USAGE_VERTEX_BUFFER_BIT
                                     : d.id == BufferId::Indices ? VK_BUFFER_USAGE_INDEX_BUFFER_BIT
                                                                 : 0;
    const VkBufferUsageFlags kind =
        d.kind == ResourceKind::Uniform ? VkBufferUsageFlags{VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT}
        : d.kind == ResourceKind::Typed
            ? VkBufferUsageFlags{VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT}
            : VkBufferUsageFlags{VK_BUFFER_USAGE_STORAGE_BUFFER_BIT};
    return kind | (d.indirect ? VkBufferUsageFlags{VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT} : VkBufferUsageFlags{0}) |
           drawn | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  }

  Buffer& buf(BufferId id) { return buffers[static_cast<std::size_t>(id)]; }

  BufferDesc& desc(BufferId id) {
    for (auto& b : plan.buffers)
      if (b.id == id) return b;
    throw std::logic_error("plan has no such buffer");
  }

  // A buffer made larger (its contents are lost), and every descriptor that named it rewritten.
  // Only for buffers that the prerecorded step does not use.
  void resize_buffer(BufferId id, std::uint64_t count) {
    BufferDesc& d = desc(id);
    VK_CHECK(vkDeviceWaitIdle(device));
    destroy(buf(id));
    d.count = count;
    buf(id) = make_buffer(d.bytes(), usage_of(d), false);
    if (staging.size < d.bytes()) {
      destroy(staging);
      staging = make_buffer(d.bytes(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
    }
    for (std::size_t i = 0; i < lowered.size(); ++i)
      for (const auto& b : lowered[i].bindings)
        if (b.buffer == id) write_descriptor(pipelines[i].set, b);
  }

  // The descriptor type of a binding follows its resource's kind: the parameter block, a storage
  // buffer, a typed buffer's texel view (uniform read, storage written), a sampled image (a texture, with its sampler
  // bound separately) or a sampler.
  VkDescriptorType descriptor_type(const Binding& b) const {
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

  void write_descriptor(VkDescriptorSet set, const Binding& b) {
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
  VkBufferView view_of(const Binding& b) {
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

  // ---- pipelines --------------------------------------------------------------------------------

  // Every compute pass runs the one HLSL source of shaders_hlsl/; the geometry-shader route's
  // stages are GLSL (shaders_glsl/), since its transform-feedback capture needs Xfb decorations
  // that Shader Model 5 HLSL cannot say and glslang's HLSL front end never emits.
  static bool geometry_route_stage(ShaderId id) {
    return id == ShaderId::SurfacePoints || id == ShaderId::SurfaceGeometry || id == ShaderId::SurfaceShade;
  }

  static std::span<const std::uint32_t> spirv_of(ShaderId id) {
    return geometry_route_stage(id) ? glsl_spirv(id) : hlsl_spirv(id);
  }

  // Every pass binds what its shader declares by construction (build_plan's bindings are read
  // from the compiled shaders, fluid/shader_bindings.h); what remains to hold is that the embedded
  // module is the one reflected: its group size.
  void check_modules() const {
    for (const PassDesc& pass : lowered) {
      const std::uint32_t reflected = shader_interface(pass.shader).group_size;
      if (reflected != 0 && reflected != pass.group_size)
        throw std::logic_error(std::string("pass '") + pass.name + "': its shader '" + shader_stem(pass.shader) +
                               "' was reflected with groups of " + std::to_string(reflected));
    }
  }

  VkShaderModule module_for(ShaderId id) {
    const auto code = spirv_of(id);
    VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    ci.codeSize = code.size_bytes();
    ci.pCode = code.data();
    VkShaderModule m;
    VK_CHECK(vkCreateShaderModule(device, &ci, alloc, &m));
    modules.push_back(m);
    return m;
  }

  void create_pipelines() {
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

  // The geometry-shader route: points in, triangles out to a transform-feedback buffer, nothing
  // rasterised (a render pass without attachments).
  void create_geometry_pipeline() {
    const PassDesc& pass = plan.surface_geometry;
    std::vector<VkDescriptorSetLayoutBinding> lb;
    for (const auto& b : pass.bindings)
      lb.push_back({b.slot, descriptor_type(b), 1, VK_SHADER_STAGE_GEOMETRY_BIT, nullptr});
    VkDescriptorSetLayoutCreateInfo lci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    lci.bindingCount = static_cast<std::uint32_t>(lb.size());
    lci.pBindings = lb.data();
    VK_CHECK(vkCreateDescriptorSetLayout(device, &lci, alloc, &gs.set_layout));
    // The geometry stage's view_proj (the identity when captured).
    const VkPushConstantRange push{VK_SHADER_STAGE_GEOMETRY_BIT, 0, sizeof(glm::mat4)};
    VkPipelineLayoutCreateInfo plci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    plci.setLayoutCount = 1;
    plci.pSetLayouts = &gs.set_layout;
    plci.pushConstantRangeCount = 1;
    plci.pPushConstantRanges = &push;
    VK_CHECK(vkCreatePipelineLayout(device, &plci, alloc, &gs.layout));
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = descriptor_pool;
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &gs.set_layout;
    VK_CHECK(vkAllocateDescriptorSets(device, &ai, &gs.set));
    for (const auto& b : pass.bindings) write_descriptor(gs.set, b);

    VkSubpassDescription sub{};
    sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    VkRenderPassCreateInfo rci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    rci.subpassCount = 1;
    rci.pSubpasses = &sub;
    VK_CHECK(vkCreateRenderPass(device, &rci, alloc, &gs_pass));
    VkFramebufferCreateInfo fci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    fci.renderPass = gs_pass;
    fci.width = 1, fci.height = 1, fci.layers = 1;
    VK_CHECK(vkCreateFramebuffer(device, &fci, alloc, &gs_framebuffer));

    std::array<VkPipelineShaderStageCreateInfo, 2> stages{};
    const ShaderId ids[2] = {ShaderId::SurfacePoints, pass.shader};
    const VkShaderStageFlagBits kinds[2] = {VK_SHADER_STAGE_VERTEX_BIT, VK_SHADER_STAGE_GEOMETRY_BIT};
    for (int i = 0; i < 2; ++i) {
      stages[i] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
      stages[i].stage = kinds[i];
      stages[i].module = module_for(ids[i]);
      stages[i].pName = "main";
    }
    VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    ia.topology = VK_PRIMITIVE_TOPOLOGY_POINT_LIST;
    const VkViewport viewport{0.0f, 0.0f, 1.0f, 1.0f, 0.0f, 1.0f};
    const VkRect2D scissor{{0, 0}, {1, 1}};
    VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    vp.viewportCount = 1, vp.pViewports = &viewport, vp.scissorCount = 1, vp.pScissors = &scissor;
    VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    rs.rasterizerDiscardEnable = VK_TRUE;
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    rs.cullMode = VK_CULL_MODE_NONE;
    rs.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkGraphicsPipelineCreateInfo gci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    gci.stageCount = 2;
    gci.pStages = stages.data();
    gci.pVertexInputState = &vi;
    gci.pInputAssemblyState = &ia;
    gci.pViewportState = &vp;
    gci.pRasterizationState = &rs;
    gci.pMultisampleState = &ms;
    gci.layout = gs.layout;
    gci.renderPass = gs_pass;
    VK_CHECK(vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &gci, alloc, &gs.pipeline));

    // Drawn: a colour and a depth attachment, the fragment stage, depth test, viewport per draw.
    std::array<VkAttachmentDescription, 2> att{};
    att[0].format = kDrawColour;
    att[0].samples = VK_SAMPLE_COUNT_1_BIT;
    att[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    att[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    att[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    att[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    att[0].finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    att[1] = att[0];
    VkFormatProperties fp{};
    vkGetPhysicalDeviceFormatProperties(physical, VK_FORMAT_D32_SFLOAT, &fp);
    if (!(fp.optimalTilingFeatures & VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT)) draw_depth = VK_FORMAT_D16_UNORM;
    att[1].format = draw_depth;
    att[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    const VkAttachmentReference colour_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    const VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkSubpassDescription drawn{};
    drawn.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    drawn.colorAttachmentCount = 1;
    drawn.pColorAttachments = &colour_ref;
    drawn.pDepthStencilAttachment = &depth_ref;
    VkRenderPassCreateInfo dci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    dci.attachmentCount = static_cast<std::uint32_t>(att.size());
    dci.pAttachments = att.data();
    dci.subpassCount = 1;
    dci.pSubpasses = &drawn;
    VK_CHECK(vkCreateRenderPass(device, &dci, alloc, &draw_pass));
    std::array<VkPipelineShaderStageCreateInfo, 3> draw_stages{stages[0], stages[1], {}};
    draw_stages[2] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    draw_stages[2].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
    draw_stages[2].module = module_for(ShaderId::SurfaceShade);
    draw_stages[2].pName = "main";
    VkPipelineRasterizationStateCreateInfo drs = rs;
    drs.rasterizerDiscardEnable = VK_FALSE;
    VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    depth.depthTestEnable = VK_TRUE;
    depth.depthWriteEnable = VK_TRUE;
    depth.depthCompareOp = VK_COMPARE_OP_LESS;
    VkPipelineColorBlendAttachmentState blend{};
    blend.colorWriteMask =
        VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
    VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    cb.attachmentCount = 1;
    cb.pAttachments = &blend;
    const std::array<VkDynamicState, 2> dynamic{VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dyn{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dyn.dynamicStateCount = static_cast<std::uint32_t>(dynamic.size());
    dyn.pDynamicStates = dynamic.data();
    gci.stageCount = static_cast<std::uint32_t>(draw_stages.size());
    gci.pStages = draw_stages.data();
    gci.pRasterizationState = &drs;
    gci.pDepthStencilState = &depth;
    gci.pColorBlendState = &cb;
    gci.pDynamicState = &dyn;
    gci.renderPass = draw_pass;
    VK_CHECK(vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &gci, alloc, &draw_pipeline));

    VkQueryPoolCreateInfo qci{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qci.queryType = VK_QUERY_TYPE_TRANSFORM_FEEDBACK_STREAM_EXT;
    qci.queryCount = 1;
    VK_CHECK(vkCreateQueryPool(device, &qci, alloc, &xfb_query));
    timings.push_back({pass.name, 0.0, 0});
  }

  void grow_xfb(std::uint64_t vertices) {
    destroy(xfb);
    xfb = make_buffer(vertices * sizeof(gpu::SurfaceVertex),
                      VK_BUFFER_USAGE_TRANSFORM_FEEDBACK_BUFFER_BIT_EXT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT, false);
    xfb_vertices = vertices;
    if (staging.size < xfb.size) {
      destroy(staging);
      staging = make_buffer(xfb.size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
    }
  }

  // The surface passes up to the field, then the draw of points through the geometry stage,
  // captured. Returns the triangles as a soup: vertices 3i, 3i + 1, 3i + 2 make triangle i.
  SurfaceMesh surface_geometry_shader() {
    if (plan.surface_passes.empty())
      throw std::logic_error(
          "surface_geometry_shader: the plan has no surface passes (build it with PlanOptions::surface)");
    if (!gs_supported)
      throw VulkanError("the geometry-shader surface needs " + gs_missing + ", which the device '" +
                        std::string(props.deviceName) + "' does not offer");
    std::size_t field_end = n_step_passes;
    while (lowered[field_end].shader != ShaderId::SurfaceField) ++field_end;
    ++field_end;
    if (xfb_vertices == 0) grow_xfb(3ull * plan.params.surface.triangle_capacity);
    const auto q = static_cast<std::uint32_t>(2 * lowered.size());
    std::array<std::uint64_t, 2> prims{};  // written, needed
    for (int attempt = 0; attempt < 2; ++attempt) {
      // The compute passes in a submission of their own: lavapipe's timestamps of compute passes
      // recorded before a draw in one command buffer read ~0.
      run_once([&](VkCommandBuffer cmd) {
        record_passes(cmd, n_step_passes, field_end);
        compute_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                        VK_PIPELINE_STAGE_GEOMETRY_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
                        VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT);
      });
      collect_timings(n_step_passes, field_end);
      run_once([&](VkCommandBuffer cmd) {
        vkCmdResetQueryPool(cmd, xfb_query, 0, 1);
        if (queries) {
          vkCmdResetQueryPool(cmd, queries, q, 2);
          vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries, q);
        }
        VkRenderPassBeginInfo rbi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
        rbi.renderPass = gs_pass;
        rbi.framebuffer = gs_framebuffer;
        rbi.renderArea = {{0, 0}, {1, 1}};
        vkCmdBeginRenderPass(cmd, &rbi, VK_SUBPASS_CONTENTS_INLINE);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, gs.pipeline);
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, gs.layout, 0, 1, &gs.set, 0, nullptr);
        const glm::mat4 identity(1.0f);
        vkCmdPushConstants(cmd, gs.layout, VK_SHADER_STAGE_GEOMETRY_BIT, 0, sizeof identity, &identity);
        const VkDeviceSize zero = 0, size = xfb.size;
        vkCmdBindTransformFeedbackBuffersEXT(cmd, 0, 1, &xfb.buffer, &zero, &size);
        vkCmdBeginQueryIndexedEXT(cmd, xfb_query, 0, 0, 0);
        vkCmdBeginTransformFeedbackEXT(cmd, 0, 0, nullptr, nullptr);
        vkCmdDrawIndirect(cmd, buf(BufferId::SurfCounts).buffer, offsetof(gpu::SurfaceCounts, draw), 1,
                          sizeof(VkDrawIndirectCommand));
        vkCmdEndTransformFeedbackEXT(cmd, 0, 0, nullptr, nullptr);
        vkCmdEndQueryIndexedEXT(cmd, xfb_query, 0, 0);
        vkCmdEndRenderPass(cmd);
        if (queries) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries, q + 1);
        compute_barrier(cmd, VK_PIPELINE_STAGE_TRANSFORM_FEEDBACK_BIT_EXT, VK_ACCESS_TRANSFORM_FEEDBACK_WRITE_BIT_EXT,
                        VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
      });
      if (queries) collect_timing_at(q, timings.size() - 1);
      VK_CHECK(vkGetQueryPoolResults(device, xfb_query, 0, 1, sizeof prims, prims.data(), sizeof prims,
                                     VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
      if (prims[1] <= prims[0]) break;
      grow_xfb(3 * (prims[1] + prims[1] / 4));  // too small: grow past what is needed, draw again
    }
    const std::uint64_t n = prims[0];
    std::vector<std::byte> bytes(n * 3 * sizeof(gpu::SurfaceVertex));
    if (!bytes.empty()) {
      run_once([&](VkCommandBuffer cmd) {
        VkBufferCopy region{0, 0, bytes.size()};
        vkCmdCopyBuffer(cmd, xfb.buffer, staging.buffer, 1, &region);
        compute_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                        VK_ACCESS_HOST_READ_BIT);
      });
      std::memcpy(bytes.data(), staging.mapped, bytes.size());
    }
    return unpack_surface_soup(bytes);
  }

  static constexpr VkFormat kDrawColour = VK_FORMAT_R8G8B8A8_UNORM;
  // D32_SFLOAT where the device draws depth in it, else D16_UNORM (which every device must).
  VkFormat draw_depth = VK_FORMAT_D32_SFLOAT;

  struct Target {  // the images of one drawn picture, released by the destructor
    Impl& impl;
    Texture image[2]{};  // colour, depth
    VkFramebuffer framebuffer = VK_NULL_HANDLE;
    Buffer readback;
    ~Target() {
      vkDestroyFramebuffer(impl.device, framebuffer, impl.alloc);
      for (Texture& i : image) impl.destroy(i);
      impl.destroy(readback);
    }
  };

  // The route drawn: the surface passes up to the field, then the points through the geometry
  // stage, rasterised through the camera and shaded, into a width x height RGBA8 picture.
  Image draw_surface_geometry_shader(const glm::dmat4& view_proj, std::uint32_t width, std::uint32_t height,
                                     const std::array<float, 4>& background) {
    if (plan.surface_passes.empty())
      throw std::logic_error(
          "draw_surface_geometry_shader: the plan has no surface passes (build it with PlanOptions::surface)");
    if (!gs_supported)
      throw VulkanError("the geometry-shader surface needs " + gs_missing + ", which the device '" +
                        std::string(props.deviceName) + "' does not offer");
    if (width == 0 || height == 0 || width > props.limits.maxFramebufferWidth ||
        height > props.limits.maxFramebufferHeight)
      throw std::invalid_argument("draw_surface_geometry_shader: a picture of " + std::to_string(width) + " x " +
                                  std::to_string(height) + " pixels; the device draws 1 to " +
                                  std::to_string(props.limits.maxFramebufferWidth) + " x " +
                                  std::to_string(props.limits.maxFramebufferHeight));
    std::size_t field_end = n_step_passes;
    while (lowered[field_end].shader != ShaderId::SurfaceField) ++field_end;
    ++field_end;
    Target t{*this};
    const VkFormat formats[2] = {kDrawColour, draw_depth};
    const VkImageUsageFlags usages[2] = {VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                         VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT};
    const VkImageAspectFlags aspects[2] = {VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_ASPECT_DEPTH_BIT};
    for (int i = 0; i < 2; ++i) make_image(t.image[i], formats[i], width, height, usages[i], aspects[i]);
    const VkImageView views[2] = {t.image[0].view, t.image[1].view};
    VkFramebufferCreateInfo fci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    fci.renderPass = draw_pass;
    fci.attachmentCount = 2;
    fci.pAttachments = views;
    fci.width = width, fci.height = height, fci.layers = 1;
    VK_CHECK(vkCreateFramebuffer(device, &fci, alloc, &t.framebuffer));
    const VkDeviceSize bytes = VkDeviceSize(width) * height * 4;
    t.readback = make_buffer(bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);

    run_once([&](VkCommandBuffer cmd) {
      record_passes(cmd, n_step_passes, field_end);
      compute_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                      VK_PIPELINE_STAGE_GEOMETRY_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
                      VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT);
      std::array<VkClearValue, 2> clear{};
      for (int c = 0; c < 4; ++c) clear[0].color.float32[c] = background[c];
      clear[1].depthStencil = {1.0f, 0};
      VkRenderPassBeginInfo rbi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
      rbi.renderPass = draw_pass;
      rbi.framebuffer = t.framebuffer;
      rbi.renderArea = {{0, 0}, {width, height}};
      rbi.clearValueCount = static_cast<std::uint32_t>(clear.size());
      rbi.pClearValues = clear.data();
      vkCmdBeginRenderPass(cmd, &rbi, VK_SUBPASS_CONTENTS_INLINE);
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, draw_pipeline);
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, gs.layout, 0, 1, &gs.set, 0, nullptr);
      const VkViewport viewport{0.0f, 0.0f, float(width), float(height), 0.0f, 1.0f};
      const VkRect2D scissor{{0, 0}, {width, height}};
      vkCmdSetViewport(cmd, 0, 1, &viewport);
      vkCmdSetScissor(cmd, 0, 1, &scissor);
      const glm::mat4 m(view_proj);
      vkCmdPushConstants(cmd, gs.layout, VK_SHADER_STAGE_GEOMETRY_BIT, 0, sizeof m, &m);
      vkCmdDrawIndirect(cmd, buf(BufferId::SurfCounts).buffer, offsetof(gpu::SurfaceCounts, draw), 1,
                        sizeof(VkDrawIndirectCommand));
      vkCmdEndRenderPass(cmd);
      VkBufferImageCopy region{};
      region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      region.imageExtent = {width, height, 1};
      vkCmdCopyImageToBuffer(cmd, t.image[0].image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, t.readback.buffer, 1,
                             &region);
      compute_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                      VK_ACCESS_HOST_READ_BIT);
    });
    collect_timings(n_step_passes, field_end);
    Image img;
    img.width = width, img.height = height;
    img.rgba.resize(bytes);
    std::memcpy(img.rgba.data(), t.readback.mapped, bytes);
    return img;
  }

  // ---- command recording ------------------------------------------------------------------------

  static void compute_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags src_access,
                              VkPipelineStageFlags dst, VkAccessFlags dst_access) {
    VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    mb.srcAccessMask = src_access;
    mb.dstAccessMask = dst_access;
    vkCmdPipelineBarrier(cmd, src, dst, 0, 1, &mb, 0, nullptr, 0, nullptr);
  }

  // Passes [begin, end) of `lowered` (the step's are [0, n_step_passes)).
  void record_passes(VkCommandBuffer cmd, std::size_t begin, std::size_t end) {
    if (queries)
      vkCmdResetQueryPool(cmd, queries, static_cast<std::uint32_t>(2 * begin),
                          static_cast<std::uint32_t>(2 * (end - begin)));
    for (std::size_t i = begin; i < end; ++i) {
      const auto& pass = lowered[i];
      const auto& p = pipelines[i];
      const auto q = static_cast<std::uint32_t>(2 * i);
      if (queries) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries, q);
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.pipeline);
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.layout, 0, 1, &p.set, 0, nullptr);
      if (pass.domain == Domain::MarkedBricks)
        vkCmdDispatchIndirect(cmd, buf(BufferId::SurfCounts).buffer, offsetof(gpu::SurfaceCounts, dispatch));
      else vkCmdDispatch(cmd, plan.groups(pass), 1, 1);
      if (queries) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries, q + 1);
      compute_barrier(
          cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
          VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
          VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
              VK_ACCESS_INDIRECT_COMMAND_READ_BIT);
    }
    // The step scalars to host-visible memory, so that step() can return dt without a transfer.
    VkBufferCopy region{0, 0, sizeof(gpu::StepState)};
    vkCmdCopyBuffer(cmd, buf(BufferId::Step).buffer, step_out.buffer, 1, &region);
    compute_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                    VK_ACCESS_HOST_READ_BIT);
  }

  void record_step() {
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    VK_CHECK(vkBeginCommandBuffer(step_cmd, &bi));
    record_passes(step_cmd, 0, n_step_passes);
    VK_CHECK(vkEndCommandBuffer(step_cmd));
  }

  void submit_and_wait(VkCommandBuffer cmd) {
    vk::submit_and_wait({vkResetFences, vkQueueSubmit, vkWaitForFences}, device, queue, cmd, fence, options.timeout_s,
                        "a submission", props.deviceName, context->lost());
  }

  // Records a one-off command buffer, submits it and waits.
  template <class F>
  void run_once(F&& record) {
    VK_CHECK(vkResetCommandBuffer(once_cmd, 0));
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(once_cmd, &bi));
    record(once_cmd);
    VK_CHECK(vkEndCommandBuffer(once_cmd));
    submit_and_wait(once_cmd);
  }

  // One timestamp pair at queries q, q + 1 added to timings[t].
  void collect_timing_at(std::uint32_t q, std::size_t t) {
    std::array<std::uint64_t, 2> ts{};
    VK_CHECK(vkGetQueryPoolResults(device, queries, q, 2, sizeof ts, ts.data(), sizeof(std::uint64_t),
                                   VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    const std::uint64_t mask = timestamp_bits >= 64 ? ~0ull : ((1ull << timestamp_bits) - 1);
    timings[t].total_ms +=
        static_cast<double>(((ts[1] & mask) - (ts[0] & mask)) & mask) * props.limits.timestampPeriod * 1e-6;
    timings[t].runs += 1;
  }

  void collect_timings(std::size_t begin, std::size_t end) {
    if (!queries || begin >= end) return;
    const auto count = static_cast<std::uint32_t>(2 * (end - begin));
    std::vector<std::uint64_t> ts(count);
    VK_CHECK(vkGetQueryPoolResults(device, queries, static_cast<std::uint32_t>(2 * begin), count,
                                   ts.size() * sizeof(std::uint64_t), ts.data(), sizeof(std::uint64_t),
                                   VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    const std::uint64_t mask = timestamp_bits >= 64 ? ~0ull : ((1ull << timestamp_bits) - 1);
    for (std::size_t i = begin; i < end; ++i) {
      const std::uint64_t t0 = ts[2 * (i - begin)] & mask, t1 = ts[2 * (i - begin) + 1] & mask;
      const std::uint64_t ticks = (t1 - t0) & mask;  // modulo the valid bits: survives a wrap
      timings[i].total_ms += static_cast<double>(ticks) * props.limits.timestampPeriod * 1e-6;
      timings[i].runs += 1;
    }
  }

  // ---- transfers --------------------------------------------------------------------------------

  void upload(BufferId id, const std::vector<std::byte>& bytes, VkDeviceSize offset = 0) {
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

  std::vector<std::byte> download(BufferId id, std::optional<VkDeviceSize> bytes = std::nullopt) {
    const VkDeviceSize size = std::min<VkDeviceSize>(bytes.value_or(plan.buffer(id).bytes()), plan.buffer(id).bytes());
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
  static void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                            VkPipelineStageFlags src, VkAccessFlags src_access, VkPipelineStageFlags dst,
                            VkAccessFlags dst_access) {
    const VkImageMemoryBarrier ib = vk::layout_barrier(image, from, to, src_access, dst_access);
    vkCmdPipelineBarrier(cmd, src, dst, 0, 0, nullptr, 0, nullptr, 1, &ib);
  }

  // The whole texture, rows tightly packed in the staging buffer (texel (x, y) at x + width y).
  VkBufferImageCopy texture_region(BufferId id) const {
    const BufferDesc& d = plan.buffer(id);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {d.width, d.height, 1};
    return region;
  }

  // The texels from the staging buffer; the image's old contents are discarded (UNDEFINED), and
  // it is left SHADER_READ_ONLY_OPTIMAL for the passes.
  void upload_texture(BufferId id, const std::vector<std::byte>& bytes) {
    if (bytes.size() != plan.buffer(id).bytes())
      throw std::logic_error("upload of " + std::to_string(bytes.size()) + " bytes into texture " +
                             plan.buffer(id).name + " of " + std::to_string(plan.buffer(id).bytes()));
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
  void download_texture(BufferId id) {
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

  std::uint64_t handle(BufferId id) { return reinterpret_cast<std::uint64_t>(buf(id).buffer); }
};

VulkanBackend::VulkanBackend(Plan plan, const VulkanOptions& options)
    : GpuBackend(std::move(plan)),
      impl_(std::make_unique<Impl>(plan_mut(), lowered(), timings(), n_step_passes(), options)) {
  set_state(State{});
}
VulkanBackend::~VulkanBackend() = default;

std::string VulkanBackend::name() const { return "vulkan"; }

std::string VulkanBackend::device_name() const {
  const auto& p = impl_->props;
  return std::string(p.deviceName) + " (" + device_type_name(p.deviceType) + ", Vulkan " +
         std::to_string(VK_API_VERSION_MAJOR(p.apiVersion)) + "." + std::to_string(VK_API_VERSION_MINOR(p.apiVersion)) +
         ")";
}

// ---- the device interface (gpu_backend.h) ----

void VulkanBackend::upload(BufferId id, const std::vector<std::byte>& bytes, std::uint64_t offset) {
  impl_->upload(id, bytes, offset);
}

std::vector<std::byte> VulkanBackend::download(BufferId id, std::optional<std::uint64_t> limit) {
  return impl_->download(id, limit);
}

void VulkanBackend::run(std::size_t begin, std::size_t end) {
  impl_->run_once([&](VkCommandBuffer cmd) { impl_->record_passes(cmd, begin, end); });
  impl_->collect_timings(begin, end);
}

void VulkanBackend::run_step() {  // the recorded step, which also copies its scalars out
  impl_->submit_and_wait(impl_->step_cmd);
  impl_->collect_timings(0, impl_->n_step_passes);
}

gpu::StepState VulkanBackend::step_state() {
  gpu::StepState st;
  std::memcpy(&st, impl_->step_out.mapped, sizeof(st));
  return st;
}

void VulkanBackend::resize(BufferId id, std::uint64_t count) { impl_->resize_buffer(id, count); }

SurfaceMesh VulkanBackend::surface_geometry_shader() { return impl_->surface_geometry_shader(); }
bool VulkanBackend::has_geometry_shader_route() const { return impl_->gs_supported; }
Image VulkanBackend::draw_surface_geometry_shader(const glm::dmat4& view_proj, std::uint32_t width,
                                                  std::uint32_t height, const std::array<float, 4>& background) {
  return impl_->draw_surface_geometry_shader(view_proj, width, height, background);
}

const std::shared_ptr<VulkanContext>& VulkanBackend::context() const { return impl_->context; }
Backend::DeviceBuffers VulkanBackend::surface_on_device() {
  const gpu::SurfaceCounts counts = run_surface("surface_on_device");
  DeviceBuffers out = particles_on_device();
  out.vertices = impl_->handle(BufferId::Vertices);
  out.indices = impl_->handle(BufferId::Indices);
  out.vertex_count = counts.n_vertices;
  out.index_count = 3u * counts.n_triangles;
  out.draw_args = impl_->handle(BufferId::SurfCounts);
  out.draw_args_offset = offsetof(gpu::SurfaceCounts, draw_indexed);
  return out;
}

Backend::DeviceBuffers VulkanBackend::particles_on_device() {
  DeviceBuffers out;
  out.particles = impl_->handle(BufferId::Particles);
  out.particle_count = n_active();
  return out;
}

std::vector<std::string> VulkanBackend::validation_messages() const { return impl_->context->validation_messages(); }

}  // namespace fluid
