// liquid_window - the simulator used as a library inside a program's own Vulkan renderer.
//
// The program does what an engine does: it opens a GLFW window, makes its own Vulkan instance
// (with the Khronos validation layer and its own messenger when asked), device, queue and
// swapchain, and calls Vulkan through the system loader; its command buffer, buffers, images and
// pipelines come from the library's small Vulkan layer (fluid/vulkan_helpers.h). It then
//   1. adopts that device for the simulator (fluid::VulkanHostDevice, with its own allocation
//      callbacks, which count what the simulator allocates),
//   2. makes a fluid::Simulation of a scene filled in from C++ (or read from a JSON file) on it,
//   3. each frame advances the simulation by the frame's simulated time, asks for the surface
//      on the device (Backend::surface_on_device: no readback of the mesh) and draws the mesh's
//      vertex and index buffers, and optionally the particle buffer as points, in its own render
//      pass, after the barrier the simulator's documentation asks for.
//
//   liquid_window [--frames N] [--screenshot FILE.png] [--validation] [--scene FILE.json]
//                 [--seconds-per-frame S] [--particles]
//
// Exit status: 0; 1 on an error (named on stderr); 3 when the validation layer printed anything.
#include <fluid/backend.h>
#include <fluid/camera.h>
#include <fluid/image.h>
#include <fluid/scene.h>
#include <fluid/simulation.h>
#include <fluid/vulkan_backend.h>
#include <fluid/vulkan_context.h>
#include <fluid/vulkan_helpers.h>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <glm/gtc/type_ptr.hpp>
#include <glm/mat4x4.hpp>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <span>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "particles_vert.h"
#include "shade_frag.h"
#include "surface_vert.h"

namespace {

namespace vk = fluid::vk;

// ---- the host's allocation callbacks, handed to the simulator --------------------------------

// Counts what is allocated through it; every allocation is freed by the time the simulation
// and its context are gone (checked at exit).
struct CountingAllocator {
  std::mutex mutex;
  std::unordered_map<void*, std::size_t> live;
  std::size_t allocations = 0, peak_bytes = 0, bytes = 0;

  static void* VKAPI_PTR allocate(void* self, std::size_t size, std::size_t alignment, VkSystemAllocationScope) {
    auto& a = *static_cast<CountingAllocator*>(self);
    alignment = std::max<std::size_t>(alignment, alignof(std::max_align_t));
    void* p = std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
    if (!p) return nullptr;
    std::lock_guard lock(a.mutex);
    a.live[p] = size;
    ++a.allocations;
    a.bytes += size;
    a.peak_bytes = std::max(a.peak_bytes, a.bytes);
    return p;
  }
  static void VKAPI_PTR release(void* self, void* p) {
    if (!p) return;
    auto& a = *static_cast<CountingAllocator*>(self);
    {
      std::lock_guard lock(a.mutex);
      auto it = a.live.find(p);
      if (it != a.live.end()) {
        a.bytes -= it->second;
        a.live.erase(it);
      }
    }
    std::free(p);
  }
  static void* VKAPI_PTR reallocate(void* self, void* old, std::size_t size, std::size_t alignment,
                                    VkSystemAllocationScope scope) {
    if (!old) return allocate(self, size, alignment, scope);
    if (size == 0) {
      release(self, old);
      return nullptr;
    }
    auto& a = *static_cast<CountingAllocator*>(self);
    std::size_t old_size = 0;
    {
      std::lock_guard lock(a.mutex);
      auto it = a.live.find(old);
      if (it != a.live.end()) old_size = it->second;
    }
    void* p = allocate(self, size, alignment, scope);
    if (!p) return nullptr;
    std::memcpy(p, old, std::min(old_size, size));
    release(self, old);
    return p;
  }
  VkAllocationCallbacks callbacks() {
    VkAllocationCallbacks c{};
    c.pUserData = this;
    c.pfnAllocation = allocate;
    c.pfnReallocation = reallocate;
    c.pfnFree = release;
    return c;
  }
};

// ---- the host's validation messenger -----------------------------------------------------------

std::atomic<int> g_validation_messages{0};

VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT, VkDebugUtilsMessageTypeFlagsEXT,
                                          const VkDebugUtilsMessengerCallbackDataEXT* d, void*) {
  ++g_validation_messages;
  std::fprintf(stderr, "validation: %s\n", d->pMessage);
  return VK_FALSE;
}

struct Options {
  int frames = 0;  // 0: until the window is closed
  std::string screenshot;
  bool validation = false;
  std::string scene_file;
  double seconds_per_frame = 1.0 / 60.0;
  bool particles = false;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "--frames") {
      o.frames = std::stoi(value());
      if (o.frames < 0) throw std::invalid_argument("--frames must be >= 0");
    } else if (a == "--screenshot") {
      o.screenshot = value();
    } else if (a == "--validation") {
      o.validation = true;
    } else if (a == "--scene") {
      o.scene_file = value();
    } else if (a == "--seconds-per-frame") {
      o.seconds_per_frame = std::stod(value());
      if (!(o.seconds_per_frame > 0.0 && o.seconds_per_frame <= 1.0))
        throw std::invalid_argument("--seconds-per-frame must be in (0, 1]");
    } else if (a == "--particles") {
      o.particles = true;
    } else {
      throw std::invalid_argument("unknown option '" + a +
                                  "' (allowed: --frames N, --screenshot FILE, --validation, --scene FILE, "
                                  "--seconds-per-frame S, --particles)");
    }
  }
  if (!o.screenshot.empty() && o.frames == 0) throw std::invalid_argument("--screenshot needs --frames N");
  return o;
}

// The scene, filled in from C++: a block of water 0.2 x 0.3 x 0.3 m at one end of a box.
fluid::Scene example_scene() {
  fluid::Scene s;
  s.name = "liquid_window";
  s.domain = {{0.0, 0.0, 0.0}, {0.6, 0.4, 0.3}};
  s.fluid.spacing = 0.015;
  s.fluid.viscosity = 0.2;
  s.blocks = {{{0.0, 0.0, 0.0}, {0.2, 0.3, 0.3}}};
  s.time.duration = 60.0;
  s.output.surface = true;
  fluid::validate_scene(s);
  return s;
}

// ---- the host's device -----------------------------------------------------------------------

struct Host {
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  std::uint32_t family = 0;
  VkQueue queue = VK_NULL_HANDLE;
  bool full_index = false;
};

Host make_host(GLFWwindow* window, bool validation) {
  Host h;
  std::uint32_t n_glfw = 0;
  const char** glfw_ext = glfwGetRequiredInstanceExtensions(&n_glfw);
  if (!glfw_ext) throw std::runtime_error("GLFW finds no Vulkan window-system extensions");
  std::vector<const char*> extensions(glfw_ext, glfw_ext + n_glfw);
  std::vector<const char*> layers;
  if (validation) {
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    layers.push_back("VK_LAYER_KHRONOS_validation");
  }
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "liquid_window";
  app.apiVersion = VK_API_VERSION_1_1;
  VkDebugUtilsMessengerCreateInfoEXT dbg{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  dbg.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  dbg.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  dbg.pfnUserCallback = on_message;
  VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ici.pNext = validation ? &dbg : nullptr;
  ici.pApplicationInfo = &app;
  ici.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  ici.ppEnabledExtensionNames = extensions.data();
  ici.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
  ici.ppEnabledLayerNames = layers.data();
  FLUID_VK_CHECK(vkCreateInstance(&ici, nullptr, &h.instance));
  if (validation) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(h.instance, "vkCreateDebugUtilsMessengerEXT"));
    if (!create) throw std::runtime_error("vkCreateDebugUtilsMessengerEXT is missing");
    FLUID_VK_CHECK(create(h.instance, &dbg, nullptr, &h.messenger));
  }
  FLUID_VK_CHECK(glfwCreateWindowSurface(h.instance, window, nullptr, &h.surface));

  std::uint32_t n = 0;
  FLUID_VK_CHECK(vkEnumeratePhysicalDevices(h.instance, &n, nullptr));
  std::vector<VkPhysicalDevice> devices(n);
  FLUID_VK_CHECK(vkEnumeratePhysicalDevices(h.instance, &n, devices.data()));
  for (VkPhysicalDevice d : devices) {
    std::uint32_t qn = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(d, &qn, nullptr);
    std::vector<VkQueueFamilyProperties> qf(qn);
    vkGetPhysicalDeviceQueueFamilyProperties(d, &qn, qf.data());
    for (std::uint32_t q = 0; q < qn && !h.physical; ++q) {
      VkBool32 present = VK_FALSE;
      FLUID_VK_CHECK(vkGetPhysicalDeviceSurfaceSupportKHR(d, q, h.surface, &present));
      const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
      if ((qf[q].queueFlags & need) == need && present) {
        h.physical = d;
        h.family = q;
      }
    }
    if (h.physical) break;
  }
  if (!h.physical) throw std::runtime_error("no Vulkan device has a queue with graphics, compute and present");

  VkPhysicalDeviceFeatures offered{};
  vkGetPhysicalDeviceFeatures(h.physical, &offered);
  VkPhysicalDeviceFeatures enabled{};
  enabled.fullDrawIndexUint32 = offered.fullDrawIndexUint32;
  h.full_index = offered.fullDrawIndexUint32 == VK_TRUE;
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qci.queueFamilyIndex = h.family;
  qci.queueCount = 1;
  qci.pQueuePriorities = &priority;
  const char* swapchain_ext = VK_KHR_SWAPCHAIN_EXTENSION_NAME;
  VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &qci;
  dci.enabledExtensionCount = 1;
  dci.ppEnabledExtensionNames = &swapchain_ext;
  dci.pEnabledFeatures = &enabled;
  FLUID_VK_CHECK(vkCreateDevice(h.physical, &dci, nullptr, &h.device));
  vkGetDeviceQueue(h.device, h.family, 0, &h.queue);
  return h;
}

// ---- the host's renderer: swapchain, render pass, two pipelines ------------------------------

// shaders/*.vert and shade.frag's push constants.
struct Push {
  glm::mat4 view_proj;
  float colour[4];
  float eye[4];    // the camera's position (world)
  float light[4];  // towards the sun (unit; fluid::camera_light)
  float point_size;
};

// What the frame is drawn with: the camera's matrix, position and sun.
struct View {
  glm::mat4 view_proj;
  glm::vec3 eye, light;
};

struct Renderer {
  const Host& h;
  vk::Device dev;  // the helpers' view of the host's device, through the simulator's context
  VkSwapchainKHR swapchain = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  VkExtent2D extent{};
  std::vector<VkImage> images;
  std::vector<VkImageView> views;
  std::vector<VkFramebuffer> framebuffers;
  std::vector<VkSemaphore> rendered;  // one per swapchain image
  vk::ImageResource depth;
  VkRenderPass pass = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline surface_pipeline = VK_NULL_HANDLE, particle_pipeline = VK_NULL_HANDLE;
  std::unique_ptr<vk::CommandContext> commands;  // its fence signalled: each frame waits for its own
  VkSemaphore acquired = VK_NULL_HANDLE;
  vk::Buffer readback;  // the screenshot, mapped

  Renderer(const Host& host, GLFWwindow* window, const fluid::VulkanContext& context)
      : h(host), dev(vk::device_of(context)) {
    dev.alloc = nullptr;  // the program's own objects: the driver's allocator, not counted as the simulator's
    VkSurfaceCapabilitiesKHR caps;
    FLUID_VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(h.physical, h.surface, &caps));
    std::uint32_t nf = 0;
    FLUID_VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(h.physical, h.surface, &nf, nullptr));
    std::vector<VkSurfaceFormatKHR> formats(nf);
    FLUID_VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(h.physical, h.surface, &nf, formats.data()));
    VkSurfaceFormatKHR chosen = formats.at(0);
    for (const auto& f : formats)
      if (f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) chosen = f;
    format = chosen.format;
    int w = 0, hgt = 0;
    glfwGetFramebufferSize(window, &w, &hgt);
    extent = caps.currentExtent.width != UINT32_MAX
                 ? caps.currentExtent
                 : VkExtent2D{static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(hgt)};
    if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT))
      throw std::runtime_error("the window's swapchain images cannot be copied from (no screenshots)");
    VkSwapchainCreateInfoKHR sci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    sci.surface = h.surface;
    sci.minImageCount = std::max(2u, caps.minImageCount);
    if (caps.maxImageCount) sci.minImageCount = std::min(sci.minImageCount, caps.maxImageCount);
    sci.imageFormat = format;
    sci.imageColorSpace = chosen.colorSpace;
    sci.imageExtent = extent;
    sci.imageArrayLayers = 1;
    sci.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    sci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    sci.preTransform = caps.currentTransform;
    sci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    sci.presentMode = VK_PRESENT_MODE_FIFO_KHR;
    sci.clipped = VK_TRUE;
    FLUID_VK_CHECK(vkCreateSwapchainKHR(h.device, &sci, nullptr, &swapchain));
    std::uint32_t ni = 0;
    FLUID_VK_CHECK(vkGetSwapchainImagesKHR(h.device, swapchain, &ni, nullptr));
    images.resize(ni);
    FLUID_VK_CHECK(vkGetSwapchainImagesKHR(h.device, swapchain, &ni, images.data()));

    depth = vk::create_image(dev, extent, VK_FORMAT_D32_SFLOAT, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                             VK_SAMPLE_COUNT_1_BIT, VK_IMAGE_ASPECT_DEPTH_BIT, "the depth buffer");

    // The render pass: clear, draw, leave the colour for presenting.
    VkAttachmentDescription att[2]{};
    att[0].format = format;
    att[0].samples = VK_SAMPLE_COUNT_1_BIT;
    att[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    att[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    att[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    att[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    att[0].finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    att[1] = att[0];
    att[1].format = VK_FORMAT_D32_SFLOAT;
    att[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    VkAttachmentReference colour_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkSubpassDescription sub{};
    sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    sub.colorAttachmentCount = 1;
    sub.pColorAttachments = &colour_ref;
    sub.pDepthStencilAttachment = &depth_ref;
    VkSubpassDependency dep{};
    dep.srcSubpass = VK_SUBPASS_EXTERNAL;
    dep.dstSubpass = 0;
    dep.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    dep.dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT;
    dep.srcAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    dep.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    VkRenderPassCreateInfo rci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    rci.attachmentCount = 2;
    rci.pAttachments = att;
    rci.subpassCount = 1;
    rci.pSubpasses = &sub;
    rci.dependencyCount = 1;
    rci.pDependencies = &dep;
    FLUID_VK_CHECK(vkCreateRenderPass(h.device, &rci, nullptr, &pass));

    for (VkImage img : images) {
      views.push_back(vk::create_view(dev, img, format, VK_IMAGE_ASPECT_COLOR_BIT));
      const VkImageView attachments[2] = {views.back(), depth.view};
      framebuffers.push_back(vk::create_framebuffer(dev, pass, attachments, extent));
      rendered.push_back(vk::create_semaphore(dev));
    }

    const VkPushConstantRange range{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(Push)};
    layout = vk::create_pipeline_layout(dev, {&range, 1});
    surface_pipeline = pipeline(surface_vert, VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST, true);
    particle_pipeline = pipeline(particles_vert, VK_PRIMITIVE_TOPOLOGY_POINT_LIST, false);
    commands = std::make_unique<vk::CommandContext>(dev, h.queue, h.family, true);
    acquired = vk::create_semaphore(dev);
    readback = vk::create_buffer(dev, VkDeviceSize{4} * extent.width * extent.height, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                 true, "the screenshot");
  }

  ~Renderer() {
    vkDeviceWaitIdle(h.device);
    vk::destroy(dev, readback);
    vkDestroySemaphore(h.device, acquired, nullptr);
    commands.reset();
    vkDestroyPipeline(h.device, surface_pipeline, nullptr);
    vkDestroyPipeline(h.device, particle_pipeline, nullptr);
    vkDestroyPipelineLayout(h.device, layout, nullptr);
    for (VkSemaphore s : rendered) vkDestroySemaphore(h.device, s, nullptr);
    for (VkFramebuffer f : framebuffers) vkDestroyFramebuffer(h.device, f, nullptr);
    for (VkImageView v : views) vkDestroyImageView(h.device, v, nullptr);
    vkDestroyRenderPass(h.device, pass, nullptr);
    depth.destroy(dev);
    vkDestroySwapchainKHR(h.device, swapchain, nullptr);
  }

  VkPipeline pipeline(std::span<const std::uint32_t> vert, VkPrimitiveTopology topology, bool mesh) {
    const VkShaderModule vs = vk::create_shader_module(dev, vert), fs = vk::create_shader_module(dev, shade_frag);
    // Both buffers are 32 bytes an element: SurfaceVertex (position, normal as float4s) and
    // gpu::Particle (position as float3 at 0).
    const VkVertexInputBindingDescription binding{0, 32, VK_VERTEX_INPUT_RATE_VERTEX};
    const VkVertexInputAttributeDescription attrs[2] = {
        {0, 0, mesh ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R32G32B32_SFLOAT, 0},
        {1, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 16}};
    const VkPipeline p = vk::PipelineBuilder()
                             .stage(VK_SHADER_STAGE_VERTEX_BIT, vs)
                             .stage(VK_SHADER_STAGE_FRAGMENT_BIT, fs)
                             .vertex_input({&binding, 1}, {attrs, mesh ? 2u : 1u})
                             .topology(topology)
                             .viewport(extent)
                             .depth(true, true, VK_COMPARE_OP_LESS)
                             .build(dev, layout, pass);
    vkDestroyShaderModule(h.device, vs, nullptr);
    vkDestroyShaderModule(h.device, fs, nullptr);
    return p;
  }

  // One frame: the simulator's buffers drawn; with `grab`, the picture copied for a screenshot.
  void draw(const fluid::Backend::DeviceBuffers& b, const View& view, bool particles, bool grab) {
    std::uint32_t index = 0;
    FLUID_VK_CHECK(vkAcquireNextImageKHR(h.device, swapchain, UINT64_MAX, acquired, VK_NULL_HANDLE, &index));
    const VkCommandBuffer cmd = commands->begin();
    // What the simulator's documentation asks of a draw from its buffers (backend.h,
    // DeviceBuffers): its compute-shader writes made visible to vertex-attribute and index reads.
    VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    mb.dstAccessMask =
        VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_INDEX_READ_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                         VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, 0, 1, &mb, 0,
                         nullptr, 0, nullptr);
    VkClearValue clear[2];
    clear[0].color = {{0.80f, 0.86f, 0.92f, 1.0f}};
    clear[1].depthStencil = {1.0f, 0};
    VkRenderPassBeginInfo rbi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rbi.renderPass = pass;
    rbi.framebuffer = framebuffers[index];
    rbi.renderArea = {{0, 0}, extent};
    rbi.clearValueCount = 2;
    rbi.pClearValues = clear;
    vkCmdBeginRenderPass(cmd, &rbi, VK_SUBPASS_CONTENTS_INLINE);
    Push push{view.view_proj,
              {0.05f, 0.25f, 0.62f, 1.0f},
              {view.eye.x, view.eye.y, view.eye.z, 0.0f},
              {view.light.x, view.light.y, view.light.z, 0.0f},
              2.0f};
    const VkDeviceSize zero = 0;
    if (b.index_count > 0) {
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, surface_pipeline);
      vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(Push),
                         &push);
      VkBuffer vb = reinterpret_cast<VkBuffer>(b.vertices);
      vkCmdBindVertexBuffers(cmd, 0, 1, &vb, &zero);
      vkCmdBindIndexBuffer(cmd, reinterpret_cast<VkBuffer>(b.indices), 0, VK_INDEX_TYPE_UINT32);
      // The count as the surface passes wrote it on the device (no host count needed).
      vkCmdDrawIndexedIndirect(cmd, reinterpret_cast<VkBuffer>(b.draw_args), b.draw_args_offset, 1, 0);
    }
    if (particles && b.particle_count > 0) {
      push.colour[0] = 0.9f;
      push.colour[1] = 0.9f;
      push.colour[2] = 1.0f;
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, particle_pipeline);
      vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(Push),
                         &push);
      VkBuffer pb = reinterpret_cast<VkBuffer>(b.particles);
      vkCmdBindVertexBuffers(cmd, 0, 1, &pb, &zero);
      vkCmdDraw(cmd, b.particle_count, 1, 0, 0);
    }
    vkCmdEndRenderPass(cmd);
    // With `grab`: the picture (PRESENT_SRC after the pass) copied for the screenshot, and back.
    if (grab)
      vk::record_readback(dev, cmd, images[index], VK_IMAGE_ASPECT_COLOR_BIT, extent, readback.buffer,
                          VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                          VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
    commands->end();
    commands->submit(acquired, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, rendered[index]);
    VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    pi.waitSemaphoreCount = 1;
    pi.pWaitSemaphores = &rendered[index];
    pi.swapchainCount = 1;
    pi.pSwapchains = &swapchain;
    pi.pImageIndices = &index;
    const VkResult pr = vkQueuePresentKHR(h.queue, &pi);
    if (pr != VK_SUBOPTIMAL_KHR) FLUID_VK_CHECK(pr);
    // The simulator runs passes on these buffers next: this frame's draw must be complete first.
    commands->wait();
  }

  fluid::Image screenshot() {
    fluid::Image img;
    img.width = extent.width;
    img.height = extent.height;
    img.rgba.resize(std::size_t{4} * extent.width * extent.height);
    std::memcpy(img.rgba.data(), readback.mapped, img.rgba.size());
    const bool bgra = format == VK_FORMAT_B8G8R8A8_UNORM || format == VK_FORMAT_B8G8R8A8_SRGB;
    for (std::size_t i = 0; i < img.rgba.size(); i += 4) {
      if (bgra) std::swap(img.rgba[i], img.rgba[i + 2]);
      img.rgba[i + 3] = 255;
    }
    return img;
  }
};

int run(const Options& opt) {
  if (!glfwInit()) throw std::runtime_error("GLFW could not start (no display?)");
  if (!glfwVulkanSupported()) throw std::runtime_error("GLFW finds no Vulkan loader");
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
  GLFWwindow* window = glfwCreateWindow(960, 540, "liquid_window: fluid as a library", nullptr, nullptr);
  if (!window) throw std::runtime_error("GLFW could not open a window");

  Host host = make_host(window, opt.validation);
  CountingAllocator counting;
  const VkAllocationCallbacks callbacks = counting.callbacks();
  int status = 0;
  {
    // 1. The simulator on the program's device.
    fluid::VulkanHostDevice hd;
    hd.instance = host.instance;
    hd.physical_device = host.physical;
    hd.device = host.device;
    hd.queue_family = host.family;
    hd.queue_index = 0;
    hd.get_instance_proc_addr = vkGetInstanceProcAddr;
    hd.allocator = &callbacks;
    hd.full_draw_index_uint32 = host.full_index;
    auto context = std::make_shared<fluid::VulkanContext>(hd);
    auto renderer = std::make_unique<Renderer>(host, window, *context);  // gone before the context

    // 2. The simulation of a scene, on that device.
    const fluid::Scene scene = opt.scene_file.empty() ? example_scene() : fluid::load_scene(opt.scene_file);
    fluid::SimulationOptions so;
    so.backend = "vulkan";
    so.backend_options.vulkan_context = context;
    so.surface = true;
    auto sim = std::make_unique<fluid::Simulation>(scene, so);
    std::printf("liquid_window: %s, %u particles, on %s\n", scene.name.c_str(),
                static_cast<unsigned>(sim->backend().particles_on_device().particle_count),
                context->device_name().c_str());

    // The camera of the scene (its render settings, else framing the domain).
    const fluid::Camera cam = fluid::scene_camera(scene);
    const double aspect = double(renderer->extent.width) / double(renderer->extent.height);
    const fluid::ClipRange clip = fluid::clip_range(cam, scene.domain);
    const View view{glm::mat4(fluid::projection_matrix(cam, aspect, clip.near, clip.far) * fluid::view_matrix(cam)),
                    glm::vec3(cam.position), glm::vec3(fluid::camera_light(cam))};

    // 3. Frames.
    for (int frame = 0; !glfwWindowShouldClose(window) && (opt.frames == 0 || frame < opt.frames); ++frame) {
      glfwPollEvents();
      sim->advance(opt.seconds_per_frame);
      const fluid::Backend::DeviceBuffers b = sim->backend().surface_on_device();
      const bool last = opt.frames > 0 && frame + 1 == opt.frames;
      renderer->draw(b, view, opt.particles, last && !opt.screenshot.empty());
      if (opt.frames > 0)
        std::printf("frame %d: t = %.3f s, %llu steps, %u triangles\n", frame, sim->time(),
                    static_cast<unsigned long long>(sim->steps()), b.index_count / 3u);
    }
    if (!opt.screenshot.empty()) {
      fluid::write_png(opt.screenshot, renderer->screenshot());
      std::printf("screenshot: %s\n", opt.screenshot.c_str());
    }
    sim.reset();
    renderer.reset();
    context.reset();
  }
  // Everything the simulator allocated through the host's callbacks is freed once it is gone.
  std::printf("allocation callbacks: %zu allocations by the simulator, peak %zu bytes, %zu still live\n",
              counting.allocations, counting.peak_bytes, counting.live.size());
  if (counting.allocations == 0) {
    std::fprintf(stderr, "error: the simulator allocated nothing through the host's callbacks\n");
    status = 1;
  } else if (!counting.live.empty()) {
    std::fprintf(stderr, "error: %zu allocations through the host's callbacks were not freed\n", counting.live.size());
    status = 1;
  }
  vkDestroyDevice(host.device, nullptr);
  vkDestroySurfaceKHR(host.instance, host.surface, nullptr);
  if (host.messenger) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(host.instance, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(host.instance, host.messenger, nullptr);
  }
  vkDestroyInstance(host.instance, nullptr);
  glfwDestroyWindow(window);
  glfwTerminate();
  if (g_validation_messages > 0) {
    std::fprintf(stderr, "error: the validation layer printed %d message(s)\n", g_validation_messages.load());
    return 3;
  }
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "liquid_window: error: %s\n", e.what());
    return 1;
  }
}
