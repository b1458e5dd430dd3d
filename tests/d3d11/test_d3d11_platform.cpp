// test_d3d11_platform.cpp - what the D3D11 backend relies on in the platform, probed with
// minimal shaders (tests/d3d11/hlsl/, compiled at build time like shaders_hlsl/): the defects found
// under Wine and the workarounds in backend_d3d11/README.md, kept as tests that show when a
// workaround can go. Plain D3D11 calls, no backend; WARP unless FLUID_D3D11_DEVICE=hardware.
#include "dxbc_util.h"

#include <catch2/catch.hpp>

#include <windows.h>

#include <d3d11.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

using fluid::test::stand_in;

template <class T>
struct Com {
  T* p = nullptr;
  Com() = default;
  Com(const Com&) = delete;
  Com& operator=(const Com&) = delete;
  ~Com() {
    if (p) p->Release();
  }
  T* operator->() const { return p; }
};

// Wine's ntdll exports wine_get_version; Windows' does not.
std::string wine_version() {
  const HMODULE ntdll = GetModuleHandleA("ntdll.dll");
  if (!ntdll) return {};
  using Fn = const char*(__cdecl*)();
  const auto fn = reinterpret_cast<Fn>(reinterpret_cast<void*>(GetProcAddress(ntdll, "wine_get_version")));
  return fn ? fn() : std::string{};
}

struct Device {
  Com<ID3D11Device> device;
  Com<ID3D11DeviceContext> ctx;
  D3D_FEATURE_LEVEL level{};
};

// A device at exactly `level`; false when the platform has none.
bool make_device(Device& d, D3D_FEATURE_LEVEL level) {
  const char* which = std::getenv("FLUID_D3D11_DEVICE");
  const D3D_DRIVER_TYPE type =
      which && std::string(which) == "hardware" ? D3D_DRIVER_TYPE_HARDWARE : D3D_DRIVER_TYPE_WARP;
  return SUCCEEDED(
      D3D11CreateDevice(nullptr, type, nullptr, 0, &level, 1, D3D11_SDK_VERSION, &d.device.p, &d.level, &d.ctx.p));
}

// A zeroed structured buffer of `n` uints with its UAV.
struct UintBuffer {
  Com<ID3D11Buffer> buffer;
  Com<ID3D11UnorderedAccessView> uav;
};

void make_uints(Device& d, UintBuffer& b, UINT n) {
  D3D11_BUFFER_DESC bd{};
  bd.ByteWidth = 4 * n;
  bd.Usage = D3D11_USAGE_DEFAULT;
  bd.BindFlags = D3D11_BIND_UNORDERED_ACCESS;
  bd.MiscFlags = D3D11_RESOURCE_MISC_BUFFER_STRUCTURED;
  bd.StructureByteStride = 4;
  const std::vector<unsigned> zero(n, 0u);
  const D3D11_SUBRESOURCE_DATA init{zero.data(), 0, 0};
  REQUIRE(SUCCEEDED(d.device->CreateBuffer(&bd, &init, &b.buffer.p)));
  D3D11_UNORDERED_ACCESS_VIEW_DESC ud{};
  ud.Format = DXGI_FORMAT_UNKNOWN;
  ud.ViewDimension = D3D11_UAV_DIMENSION_BUFFER;
  ud.Buffer.NumElements = n;
  REQUIRE(SUCCEEDED(d.device->CreateUnorderedAccessView(b.buffer.p, &ud, &b.uav.p)));
}

std::vector<unsigned> read_uints(Device& d, UintBuffer& b, UINT n) {
  D3D11_BUFFER_DESC bd{};
  bd.ByteWidth = 4 * n;
  bd.Usage = D3D11_USAGE_STAGING;
  bd.CPUAccessFlags = D3D11_CPU_ACCESS_READ;
  Com<ID3D11Buffer> staging;
  REQUIRE(SUCCEEDED(d.device->CreateBuffer(&bd, nullptr, &staging.p)));
  d.ctx->CopyResource(staging.p, b.buffer.p);
  D3D11_MAPPED_SUBRESOURCE m{};
  REQUIRE(SUCCEEDED(d.ctx->Map(staging.p, 0, D3D11_MAP_READ, 0, &m)));
  std::vector<unsigned> out(n);
  std::memcpy(out.data(), m.pData, 4 * n);
  d.ctx->Unmap(staging.p, 0);
  return out;
}

}  // namespace

TEST_CASE("platform: a write through UAV u8 lands, or the device is Wine's, whose d3d11 drops it",
          "[d3d11][platform]") {
  // The workaround (backend_d3d11/README.md, "Wine"): the backend asks for feature level 11_0 and
  // the plan numbers each pass's UAVs from u0 (at most 8). Should this test find u8 honoured
  // under Wine, the backend could again use the registers of 11_1.
  Device d;
  if (!make_device(d, D3D_FEATURE_LEVEL_11_1)) {
    SUCCEED("no feature level 11_1 device here: nothing beyond u7 can be bound");
    return;
  }
  const std::vector<unsigned char> code = stand_in("uav_slots.hlsl");
  Com<ID3D11ComputeShader> cs;
  REQUIRE(SUCCEEDED(d.device->CreateComputeShader(code.data(), code.size(), nullptr, &cs.p)));
  constexpr UINT n = 64;
  UintBuffer low, high;
  make_uints(d, low, n);
  make_uints(d, high, n);
  d.ctx->CSSetShader(cs.p, nullptr, 0);
  d.ctx->CSSetUnorderedAccessViews(0, 1, &low.uav.p, nullptr);
  d.ctx->CSSetUnorderedAccessViews(8, 1, &high.uav.p, nullptr);
  d.ctx->Dispatch(1, 1, 1);
  ID3D11UnorderedAccessView* none = nullptr;
  d.ctx->CSSetUnorderedAccessViews(0, 1, &none, nullptr);
  d.ctx->CSSetUnorderedAccessViews(8, 1, &none, nullptr);
  const std::vector<unsigned> a = read_uints(d, low, n), b = read_uints(d, high, n);
  std::size_t low_ok = 0, high_ok = 0;
  for (UINT i = 0; i < n; ++i) low_ok += a[i] == i + 1, high_ok += b[i] == i + 1;
  CHECK(low_ok == n);  // u0 works everywhere
  const std::string wine = wine_version();
  INFO("Wine " << (wine.empty() ? "absent" : wine) << "; u8 written in " << high_ok << " of " << n << " elements");
  if (high_ok == n) {
    SUCCEED("u8 is honoured at feature level 11_1"
            << (wine.empty() ? "" : " (Wine " + wine + ": the workaround may go)"));
  } else {
    CHECK(high_ok == 0);        // dropped whole, not in part
    CHECK_FALSE(wine.empty());  // a real 11_1 device must honour u8: only Wine is known to drop it
    WARN("Wine " << wine << " drops writes through u8 at feature level 11_1: the backend's 11_0 registers are needed");
  }
}

TEST_CASE("platform: InterlockedAdd on a RWStructuredBuffer<uint> counts every thread", "[d3d11][platform]") {
  // grid_count.hlsl ranks particles in their cells this way.
  Device d;
  REQUIRE(make_device(d, D3D_FEATURE_LEVEL_11_0));
  const std::vector<unsigned char> code = stand_in("atomic_count.hlsl");
  Com<ID3D11ComputeShader> cs;
  REQUIRE(SUCCEEDED(d.device->CreateComputeShader(code.data(), code.size(), nullptr, &cs.p)));
  constexpr UINT threads = 4096, bins = 16;
  UintBuffer counts, ranks;
  make_uints(d, counts, bins);
  make_uints(d, ranks, threads);
  d.ctx->CSSetShader(cs.p, nullptr, 0);
  ID3D11UnorderedAccessView* views[] = {counts.uav.p, ranks.uav.p};
  d.ctx->CSSetUnorderedAccessViews(0, 2, views, nullptr);
  d.ctx->Dispatch(threads / 128, 1, 1);
  ID3D11UnorderedAccessView* none[] = {nullptr, nullptr};
  d.ctx->CSSetUnorderedAccessViews(0, 2, none, nullptr);
  const std::vector<unsigned> c = read_uints(d, counts, bins), r = read_uints(d, ranks, threads);
  for (UINT k = 0; k < bins; ++k) CHECK(c[k] == threads / bins);
  // The ranks within each bin are a permutation of 0 .. count - 1.
  std::vector<std::vector<int>> seen(bins, std::vector<int>(threads / bins, 0));
  std::size_t bad = 0;
  for (UINT i = 0; i < threads; ++i) {
    const UINT bin = (i * 7u) % bins;
    if (r[i] < threads / bins && seen[bin][r[i]]++ == 0) continue;
    ++bad;
  }
  CHECK(bad == 0);
}
