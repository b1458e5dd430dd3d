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

# The table of every shader's bindings (fluid/shader_bindings.h), read from the compiled SPIR-V
# by the build tool tools/shader_bindings and held there to the resource table: compiled into
# fluid_core, whose build_plan makes the passes' bindings from it.
add_custom_command(
  OUTPUT ${FLUID_SHADER_BINDINGS_SOURCE}
  COMMAND fluid_shader_bindings ${FLUID_SHADER_BINDINGS_SOURCE} ${fluid_shaders_hlsl_REFLECT}
  DEPENDS fluid_shader_bindings ${fluid_shaders_hlsl_REFLECT_DEPENDS}
  COMMENT "Shader bindings: the compiled shaders against the resource table"
  VERBATIM)
add_custom_target(fluid_shader_bindings_table DEPENDS ${FLUID_SHADER_BINDINGS_SOURCE})
