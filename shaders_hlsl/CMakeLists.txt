# The one source of every compute pass (Shader Model 5 HLSL): compiled here to SPIR-V with
# glslang's HLSL front end, validated with spirv-val and embedded as hlsl_spirv(ShaderId) for the
# Vulkan backend; the same table is compiled to DXBC for the Direct3D 11 backend
# (backend_d3d11/CMakeLists.txt).
include(${CMAKE_SOURCE_DIR}/cmake/FluidShaders.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/Shaders.cmake)  # FLUID_HLSL_SHADERS
fluid_embed_spirv(
  TARGET fluid_shaders_hlsl
  FUNCTION hlsl_spirv
  HLSL
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/core/include ${FLUID_GENERATED_INCLUDE}
  SOURCES ${FLUID_HLSL_SHADERS})
