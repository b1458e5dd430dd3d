// The simulation on a device the host program made (VulkanHostDevice): the same bits as on a
// device of its own, every object allocated through the host's callbacks and freed, the surface
// left in buffers the host can draw, and clear errors for handles that cannot be adopted.
#include "fluid/vulkan_backend.h"
#include "fluid/vulkan_context.h"
#include "test_util.h"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

using namespace fluid;
using namespace fluid::test;

namespace {

// Allocation callbacks that count what goes through them.
struct Counting {
  std::mutex mutex;
  std::unordered_map<void*, std::size_t> live;
  std::size_t allocations = 0;

  static void* VKAPI_PTR allocate(void* self, std::size_t size, std::size_t alignment, VkSystemAllocationScope) {
    auto& c = *static_cast<Counting*>(self);
    alignment = std::max<std::size_t>(alignment, alignof(std::max_align_t));
    void* p = std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
    if (!p) return nullptr;
    std::lock_guard lock(c.mutex);
    c.live[p] = size;
    ++c.allocations;
    return p;
  }
  static void VKAPI_PTR release(void* self, void* p) {
    if (!p) return;
    auto& c = *static_cast<Counting*>(self);
    {
      std::lock_guard lock(c.mutex);
      c.live.erase(p);
    }
    std::free(p);
  }
  static void* VKAPI_PTR reallocate(void* self, void* old, std::size_t size, std::size_t alignment,
                                    VkSystemAllocationScope scope) {
    if (!old) return allocate(self, size, alignment, scope);
    std::size_t old_size = 0;
    {
      auto& c = *static_cast<Counting*>(self);
      std::lock_guard lock(c.mutex);
      old_size = c.live.count(old) ? c.live[old] : 0;
    }
    void* p = size ? allocate(self, size, alignment, scope) : nullptr;
    if (p) std::memcpy(p, old, std::min(old_size, size));
    release(self, old);
    return p;
  }
  VkAllocationCallbacks callbacks() {
    VkAllocationCallbacks cb{};
    cb.pUserData = this;
    cb.pfnAllocation = allocate;
    cb.pfnReallocation = reallocate;
    cb.pfnFree = release;
    return cb;
  }
  std::size_t live_count() {
    std::lock_guard lock(mutex);
    return live.size();
  }
};

// The handles of a context the "host" made, for another context to adopt.
VulkanHostDevice host_of(const VulkanContext& own, const VkAllocationCallbacks* cb) {
  VulkanHostDevice h;
  h.instance = own.instance();
  h.physical_device = own.physical_device();
  h.device = own.device();
  h.queue_family = own.queue_family();
  h.allocator = cb;
  h.full_draw_index_uint32 = own.full_draw_index_uint32();
  return h;
}

}  // namespace

TEST_CASE("the simulation on a host's own Vulkan device gives the same bits and allocates through its callbacks",
          "[vulkan][host]") {
  const Scene scene = small_dam_break();
  const auto seeded = seed_particles(scene);
  PlanOptions po;
  po.surface = true;
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(seeded.size()), po);
  VulkanContextOptions co;
  co.validation = true;
  auto own = std::make_shared<VulkanContext>(co);  // stands for the host's instance and device
  Counting counting;
  const VkAllocationCallbacks cb = counting.callbacks();

  VulkanOptions mine;
  mine.context = own;
  VulkanBackend reference(plan, mine);
  reference.set_state(initial_state(seeded));
  for (int i = 0; i < 20; ++i) reference.step();
  const Snapshot expected = reference.snapshot();
  const std::size_t expected_triangles = reference.extract_surface().triangles.size();
  {
    VulkanOptions hosted;
    hosted.context = std::make_shared<VulkanContext>(host_of(*own, &cb));
    REQUIRE(hosted.context->adopted());
    REQUIRE(hosted.context->device() == own->device());
    VulkanBackend vk(plan, hosted);
    CHECK(counting.allocations > 0);  // its buffers, pipelines, pools ... through the host's callbacks
    vk.set_state(initial_state(seeded));
    for (int i = 0; i < 20; ++i) vk.step();
    const Snapshot got = vk.snapshot();
    CHECK(particles_differing_in_bits(got.particles, expected.particles) == 0);
    // The surface where the host draws it from, as many triangles as the readback's.
    const Backend::DeviceBuffers b = vk.surface_on_device();
    CHECK(b.vertices != 0);
    CHECK(b.indices != 0);
    CHECK(b.particles != 0);
    CHECK(b.index_count == 3 * expected_triangles);
    CHECK(b.particle_count == seeded.size());
    // The indexed-draw arguments on the device, for an indirect draw (interop.h, SurfaceCounts).
    REQUIRE(b.draw_args != 0);
    const std::vector<std::byte> raw = vk.read_buffer(ResourceId::SurfCounts);
    REQUIRE(raw.size() >= b.draw_args_offset + 5 * sizeof(std::uint32_t));
    std::uint32_t args[5];
    std::memcpy(args, raw.data() + b.draw_args_offset, sizeof(args));
    CHECK(args[0] == b.index_count);
    CHECK(args[1] == 1u);
    CHECK(args[2] == 0u);
    CHECK(args[3] == 0u);
    CHECK(args[4] == 0u);
    // The geometry-shader route needs features the host did not declare enabled.
    CHECK_FALSE(vk.has_geometry_shader_route());
    CHECK_THROWS_WITH(vk.surface_geometry_shader(), Catch::Contains("geometry_and_transform_feedback"));
  }
  CHECK(counting.live_count() == 0);  // all freed once the backend and the adopted context are gone
  // The host's instance keeps its own messenger: the layer's messages about the adopted use
  // reach the host's log.
  for (const auto& m : own->validation_messages()) UNSCOPED_INFO(m);
  CHECK(own->validation_messages().empty());
}

TEST_CASE("adopting a host's device names what cannot be adopted", "[vulkan][host]") {
  auto own = std::make_shared<VulkanContext>();
  VulkanHostDevice h = host_of(*own, nullptr);
  SECTION("a null handle") {
    h.device = VK_NULL_HANDLE;
    CHECK_THROWS_WITH(VulkanContext{h}, Catch::Contains("instance, physical_device and device must all be set"));
  }
  SECTION("a queue family the device does not have") {
    h.queue_family = 99;
    CHECK_THROWS_WITH(VulkanContext{h}, Catch::Contains("queue family 99 requested"));
  }
  SECTION("a queue index beyond the family's queues") {
    h.queue_index = 1000;
    CHECK_THROWS_WITH(VulkanContext{h}, Catch::Contains("queue index 1000 requested"));
  }
}
