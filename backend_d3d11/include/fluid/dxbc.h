// dxbc.h - shaders compiled to DXBC at build time (cmake/FluidDxbc.cmake) and embedded.
#pragma once

#include <span>
#include <string_view>
#include <vector>

namespace fluid {

// One compiled HLSL file: its name under shaders_hlsl/ ("density.hlsl", "surface_points.vs.hlsl"),
// the profile it was compiled for (cs_5_0, vs_5_0, gs_5_0) and its DXBC container.
struct EmbeddedDxbc {
  std::string_view file;
  std::string_view profile;
  std::span<const unsigned char> code;
};

// Every file of shaders_hlsl/'s table (backend_d3d11/CMakeLists.txt), sorted by name.
std::vector<EmbeddedDxbc> hlsl_dxbc();

}  // namespace fluid
