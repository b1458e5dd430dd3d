// d3d11_check.cpp - HRESULT names for the errors Direct3D 11 and DXGI return.
#include "d3d11_check.h"

#include <dxgi.h>

#include <cstdio>

namespace fluid::d3d {

namespace {

const char* hresult_name(HRESULT hr) {
  switch (static_cast<unsigned long>(hr)) {
    case 0x80004001ul: return "E_NOTIMPL";
    case 0x80004002ul: return "E_NOINTERFACE";
    case 0x80004003ul: return "E_POINTER";
    case 0x80004005ul: return "E_FAIL";
    case 0x8007000Eul: return "E_OUTOFMEMORY";
    case 0x80070057ul: return "E_INVALIDARG";
    case 0x887A0001ul: return "DXGI_ERROR_INVALID_CALL";
    case 0x887A0002ul: return "DXGI_ERROR_NOT_FOUND";
    case 0x887A0004ul: return "DXGI_ERROR_UNSUPPORTED";
    case 0x887A0005ul: return "DXGI_ERROR_DEVICE_REMOVED";
    case 0x887A0006ul: return "DXGI_ERROR_DEVICE_HUNG";
    case 0x887A0007ul: return "DXGI_ERROR_DEVICE_RESET";
    case 0x887A000Aul: return "DXGI_ERROR_WAS_STILL_DRAWING";
    case 0x887A0020ul: return "DXGI_ERROR_DRIVER_INTERNAL_ERROR";
    case 0x887A002Dul: return "DXGI_ERROR_SDK_COMPONENT_MISSING";
    case 0x887C0001ul: return "D3D11_ERROR_TOO_MANY_UNIQUE_STATE_OBJECTS";
    case 0x887C0002ul: return "D3D11_ERROR_FILE_NOT_FOUND";
    case 0x887C0003ul: return "D3D11_ERROR_TOO_MANY_UNIQUE_VIEW_OBJECTS";
    case 0x887C0004ul: return "D3D11_ERROR_DEFERRED_CONTEXT_MAP_WITHOUT_INITIAL_DISCARD";
    default: return nullptr;
  }
}

}  // namespace

std::string hresult_text(HRESULT hr) {
  char code[16];
  std::snprintf(code, sizeof code, "0x%08lX", static_cast<unsigned long>(hr));
  const char* name = hresult_name(hr);
  return name ? std::string(code) + " (" + name + ")" : std::string(code);
}

void fail(HRESULT hr, const char* call, ID3D11Device* device) {
  std::string message = std::string(call) + " failed: " + hresult_text(hr);
  if (device && (hr == DXGI_ERROR_DEVICE_REMOVED || hr == DXGI_ERROR_DEVICE_RESET || hr == DXGI_ERROR_DEVICE_HUNG))
    message += "; device removed reason " + hresult_text(device->GetDeviceRemovedReason());
  throw D3D11Error(message);
}

}  // namespace fluid::d3d
