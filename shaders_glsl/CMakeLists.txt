include(${CMAKE_SOURCE_DIR}/cmake/FluidShaders.cmake)
fluid_embed_spirv(
  TARGET fluid_shaders_glsl
  FUNCTION glsl_spirv
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/core/include
  SOURCES
    grid_clear.comp grid_count.comp scan_local.comp scan_blocks.comp scan_add.comp
    grid_scatter.comp density.comp forces.comp timestep.comp integrate.comp wall_collision.comp
    terrain_collision.comp
    # The variants (shaders_hlsl/Shaders.cmake's form): a file compiled with defines.
    density_terrain=density.comp:FLUID_TERRAIN_SHARE
    forces_terrain=forces.comp:FLUID_TERRAIN_SHARE
    forces_inviscid=forces.comp:FLUID_INVISCID
    forces_terrain_inviscid=forces.comp:FLUID_TERRAIN_SHARE,FLUID_INVISCID
    surface_clear.comp surface_mark.comp surface_scan_local.comp surface_scan_blocks.comp surface_scan_add.comp
    surface_compact.comp surface_field.comp surface_classify.comp surface_generate.comp
    surface_points.vert surface_geometry.geom surface_shade.frag)
add_subdirectory(render)
