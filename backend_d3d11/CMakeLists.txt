# backend_d3d11: lowers the core's Plan to Direct3D 11 compute (Windows; MSVC or mingw-w64).
# The HLSL is embedded as text (every .hlsl/.hlsli of shaders_hlsl/ and fluid/interop.h) and
# compiled with D3DCompile when the device is made; no compiled blob is committed or built.
include(${CMAKE_SOURCE_DIR}/cmake/FluidText.cmake)
fluid_embed_text(TARGET fluid_hlsl_text FUNCTION hlsl_text
                 DIRECTORY ${CMAKE_SOURCE_DIR}/shaders_hlsl PATTERNS *.hlsl *.hlsli
                 FILES fluid/interop.h=${CMAKE_SOURCE_DIR}/core/include/fluid/interop.h)

add_library(fluid_d3d11 STATIC src/d3d11_backend.cpp src/d3d11_shaders.cpp src/d3d11_check.cpp)
target_include_directories(fluid_d3d11 PUBLIC include)
target_link_libraries(fluid_d3d11 PUBLIC fluid_core PRIVATE fluid_hlsl_text d3d11 dxgi)
target_compile_definitions(fluid_d3d11 PRIVATE NOMINMAX WIN32_LEAN_AND_MEAN)
fluid_warnings(fluid_d3d11)
if(MINGW)
  # mingw-w64's import library for the d3dcompiler_47.dll that ships with Windows (its plain
  # libd3dcompiler.a may name an older DLL).
  target_link_libraries(fluid_d3d11 PRIVATE d3dcompiler_47)
  # D3D11_SO_DECLARATION_ENTRY and friends are filled positionally on purpose.
  target_compile_options(fluid_d3d11 PRIVATE -Wno-missing-field-initializers)
else()
  target_link_libraries(fluid_d3d11 PRIVATE d3dcompiler)
endif()
