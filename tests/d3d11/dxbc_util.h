// dxbc_util.h - the stand-in shaders of the D3D11 tests (tests/d3d11/hlsl/, compiled to DXBC at build
// time by tests/CMakeLists.txt, fluid_test_dxbc), by file name.
#pragma once

#include "fluid/dxbc.h"

#include <catch2/catch.hpp>

#include <string_view>
#include <vector>

namespace fluid {
std::vector<EmbeddedDxbc> test_dxbc();
}

namespace fluid::test {

inline std::vector<unsigned char> stand_in(std::string_view file) {
  for (const EmbeddedDxbc& e : test_dxbc())
    if (e.file == file) return {e.code.begin(), e.code.end()};
  FAIL("no stand-in shader " << file);
  return {};
}

}  // namespace fluid::test
