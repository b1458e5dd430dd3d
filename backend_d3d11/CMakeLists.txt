# backend_d3d11: lowers the core's Plan to Direct3D 11 compute (Windows; MSVC or mingw-w64).
# Every HLSL entry point of shaders_hlsl/ is compiled to DXBC at build time (cmake/FluidDxbc.cmake:
# fxc with MSVC, vkd3d-compiler in the mingw-w64 cross build) and embedded; nothing is compiled
# at run time.
include(${CMAKE_SOURCE_DIR}/cmake/FluidDxbc.cmake)
include(${CMAKE_SOURCE_DIR}/shaders_hlsl/Shaders.cmake)  # FLUID_HLSL_SHADERS: the one table of entry points
fluid_embed_dxbc(TARGET fluid_hlsl_dxbc FUNCTION hlsl_dxbc
                 DIRECTORY ${CMAKE_SOURCE_DIR}/shaders_hlsl SOURCES ${FLUID_HLSL_SHADERS}
                 INCLUDES ${CMAKE_SOURCE_DIR}/shaders_hlsl ${CMAKE_SOURCE_DIR}/core/include ${FLUID_GENERATED_INCLUDE})

add_library(fluid_d3d11 STATIC src/d3d11_backend.cpp src/d3d11_shaders.cpp src/d3d11_check.cpp)
target_sources(fluid_d3d11 PRIVATE src/d3d11_resources.cpp src/d3d11_geometry.cpp)
target_include_directories(fluid_d3d11 PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fluid_d3d11 PUBLIC fluid_core PRIVATE fluid_hlsl_dxbc d3d11 dxgi)
target_compile_definitions(fluid_d3d11 PRIVATE NOMINMAX WIN32_LEAN_AND_MEAN)
fluid_warnings(fluid_d3d11)
# D3DReflect (the compiled shaders' resources held against their passes) is d3dcompiler's.
if(MINGW)
  # mingw-w64's import library for the d3dcompiler_47.dll that ships with Windows (its plain
  # libd3dcompiler.a may name an older DLL).
  target_link_libraries(fluid_d3d11 PRIVATE d3dcompiler_47)
  # D3D11_SO_DECLARATION_ENTRY and friends are filled positionally on purpose.
  target_compile_options(fluid_d3d11 PRIVATE -Wno-missing-field-initializers)
else()
  target_link_libraries(fluid_d3d11 PRIVATE d3dcompiler)
endif()
