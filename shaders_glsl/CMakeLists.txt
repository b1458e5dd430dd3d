# The GLSL stages of the geometry-shader route to the surface (docs/method.md §3, the paper's route):
# its transform-feedback capture needs Xfb decorations on the geometry stage's outputs, which
# Shader Model 5 HLSL cannot say and glslang's HLSL front end never emits. Every compute pass is
# written once, in shaders_hlsl/ (compiled to SPIR-V there and to DXBC for Direct3D 11). The
# render shaders are in render_vulkan/shaders/.
include(${CMAKE_SOURCE_DIR}/cmake/FluidShaders.cmake)
fluid_embed_spirv(
  TARGET fluid_shaders_glsl
  FUNCTION glsl_spirv
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/core/include ${FLUID_GENERATED_INCLUDE}
  SOURCES surface_points.vert surface_geometry.geom surface_shade.frag)
