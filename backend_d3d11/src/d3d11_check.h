// d3d11_check.h - every HRESULT checked: a failure throws D3D11Error naming the call and its
// code (with its name where known, and the device-removed reason when the device is gone).
#pragma once

#include "fluid/d3d11_backend.h"

#ifndef NOMINMAX
#define NOMINMAX
#endif
#ifndef WIN32_LEAN_AND_MEAN
#define WIN32_LEAN_AND_MEAN
#endif
#include <windows.h>

#include <d3d11.h>

#include <string>

namespace fluid::d3d {

// "0x887A0005 (DXGI_ERROR_DEVICE_REMOVED)".
std::string hresult_text(HRESULT hr);

// Throws D3D11Error("<call> failed: <hresult_text>"); with a device, also its removed reason.
[[noreturn]] void fail(HRESULT hr, const char* call, ID3D11Device* device = nullptr);

inline void check(HRESULT hr, const char* call, ID3D11Device* device = nullptr) {
  if (FAILED(hr)) fail(hr, call, device);
}

}  // namespace fluid::d3d

// The call's text is its name in the message.
#define D3D_CHECK(call) ::fluid::d3d::check((call), #call)
#define D3D_CHECK_DEV(device, call) ::fluid::d3d::check((call), #call, (device))
