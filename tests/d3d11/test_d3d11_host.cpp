// The D3D11 backend on the host program's own device and immediate context
// (D3D11Options::host_device): the same bits as on a device of its own, the surface and the
// particles handed out as shader resource views of that device, the device referenced while in
// use and released after, and clear errors for what cannot be adopted. WARP unless
// FLUID_D3D11_DEVICE=hardware.
#include "fluid/d3d11_backend.h"
#include "test_util.h"

#include <catch2/catch.hpp>

#include <windows.h>

#include <d3d11.h>

#include <cstdlib>
#include <string>

using namespace fluid;
using namespace fluid::test;

namespace {

bool hardware() {
  const char* d = std::getenv("FLUID_D3D11_DEVICE");
  return d && std::string(d) == "hardware";
}

// A device the "host" makes, as an engine's renderer would.
struct HostDevice {
  ID3D11Device* device = nullptr;
  ID3D11DeviceContext* context = nullptr;
  HostDevice() {
    const D3D_FEATURE_LEVEL level = D3D_FEATURE_LEVEL_11_0;
    const HRESULT hr = D3D11CreateDevice(nullptr, hardware() ? D3D_DRIVER_TYPE_HARDWARE : D3D_DRIVER_TYPE_WARP, nullptr,
                                         0, &level, 1, D3D11_SDK_VERSION, &device, nullptr, &context);
    REQUIRE(SUCCEEDED(hr));
  }
  ~HostDevice() {
    if (context) context->Release();
    if (device) device->Release();
  }
  ULONG references() const {
    device->AddRef();
    return device->Release();
  }
};

D3D11Options own_options() {
  D3D11Options o;
  o.warp = !hardware();
  return o;
}

}  // namespace

TEST_CASE("D3D11 on the host's own device gives the same bits and hands out its buffers", "[d3d11][host]") {
  const Scene scene = small_dam_break();
  const auto seeded = seed_particles(scene);
  PlanOptions po;
  po.surface = true;
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(seeded.size()), po);
  D3D11Backend own(plan, own_options());
  own.set_state(initial_state(seeded));
  for (int i = 0; i < 20; ++i) own.step();
  const Snapshot expected = own.snapshot();
  const std::size_t expected_triangles = own.extract_surface().triangles.size();

  HostDevice host;
  const ULONG before = host.references();
  {
    D3D11Options o;
    o.host_device = host.device;
    o.host_context = host.context;
    D3D11Backend dx(plan, o);
    REQUIRE(dx.adopted_device());
    CHECK(host.references() > before);  // held while in use
    dx.set_state(initial_state(seeded));
    for (int i = 0; i < 20; ++i) dx.step();
    const Snapshot got = dx.snapshot();
    CHECK(particles_differing_in_bits(got.particles, expected.particles) == 0);

    const Backend::DeviceBuffers b = dx.surface_on_device();
    CHECK(b.index_count == 3 * expected_triangles);
    CHECK(b.particle_count == seeded.size());
    // Shader resource views of the host's device, structured buffers of the interop.h layouts.
    for (const std::uint64_t handle : {b.vertices, b.indices, b.particles}) {
      REQUIRE(handle != 0);
      auto* srv = reinterpret_cast<ID3D11ShaderResourceView*>(handle);
      ID3D11Device* owner = nullptr;
      srv->GetDevice(&owner);
      CHECK(owner == host.device);
      owner->Release();
      D3D11_SHADER_RESOURCE_VIEW_DESC d{};
      srv->GetDesc(&d);
      CHECK(d.ViewDimension == D3D11_SRV_DIMENSION_BUFFER);
    }
    // The indexed-draw arguments, in a buffer made for indirect draws.
    REQUIRE(b.draw_args != 0);
    D3D11_BUFFER_DESC ad{};
    reinterpret_cast<ID3D11Buffer*>(b.draw_args)->GetDesc(&ad);
    CHECK((ad.MiscFlags & D3D11_RESOURCE_MISC_DRAWINDIRECT_ARGS) != 0);
    CHECK(ad.ByteWidth >= b.draw_args_offset + 5 * sizeof(std::uint32_t));
    D3D11_SHADER_RESOURCE_VIEW_DESC vd{};
    reinterpret_cast<ID3D11ShaderResourceView*>(b.vertices)->GetDesc(&vd);
    CHECK(vd.Buffer.NumElements >= b.vertex_count);
  }
  CHECK(host.references() == before);  // released with the backend
}

TEST_CASE("D3D11 names what cannot be adopted as the host's device", "[d3d11][host][errors]") {
  const Scene scene = small_dam_break();
  const Plan plan = build_plan(scene, static_cast<std::uint32_t>(seed_particles(scene).size()));
  HostDevice host, other;
  D3D11Options o;
  o.host_device = host.device;
  SECTION("with WARP") {
    o.warp = true;
    CHECK_THROWS_WITH(D3D11Backend(plan, o), Catch::Contains("not to be combined with WARP"));
  }
  SECTION("a context of another device") {
    o.host_context = other.context;
    CHECK_THROWS_WITH(D3D11Backend(plan, o), Catch::Contains("host_context is not a context of host_device"));
  }
  SECTION("the debug layer of a device made without it") {
    o.debug_layer = true;
    CHECK_THROWS_WITH(D3D11Backend(plan, o), Catch::Contains("D3D11_CREATE_DEVICE_DEBUG"));
  }
}
