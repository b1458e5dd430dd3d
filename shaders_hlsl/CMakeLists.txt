# The HLSL tree (Shader Model 5): compiled here to SPIR-V with glslang's HLSL front end,
# validated with spirv-val and embedded as hlsl_spirv(ShaderId), for the vulkan-hlsl backend
# that proves these sources against the CPU reference and the GLSL tree. The same sources are
# what a Direct3D 11 backend compiles with D3DCompile.
include(${CMAKE_SOURCE_DIR}/cmake/FluidShaders.cmake)
set(FLUID_HLSL_SHADERS
    grid_clear.hlsl grid_count.hlsl scan_local.hlsl scan_blocks.hlsl scan_add.hlsl
    grid_scatter.hlsl density.hlsl forces.hlsl timestep.hlsl integrate.hlsl wall_collision.hlsl
    terrain_collision.hlsl density_terrain.hlsl forces_terrain.hlsl forces_inviscid.hlsl forces_terrain_inviscid.hlsl
    surface_clear.hlsl surface_mark.hlsl surface_scan_local.hlsl surface_scan_blocks.hlsl surface_scan_add.hlsl
    surface_compact.hlsl surface_field.hlsl surface_classify.hlsl surface_generate.hlsl
    surface_points.vs.hlsl surface_geometry.gs.hlsl)
fluid_embed_spirv(
  TARGET fluid_shaders_hlsl
  FUNCTION hlsl_spirv
  HLSL
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/core/include
  SOURCES ${FLUID_HLSL_SHADERS})
