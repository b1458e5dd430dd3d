# The shader table: one entry per compiled shader (ShaderId, fluid::shader_stem), as
#   <file>                              the stem is the file's name up to its first dot
#   <stem>=<file>:<DEFINE>[,<DEFINE>]   a variant: <file> compiled with each DEFINE set to 1
# The stage follows the file name (.hlsl compute, .vs.hlsl vertex, .gs.hlsl geometry; GLSL:
# .comp, .vert, .geom, .frag). FLUID_HLSL_SHADERS is compiled to SPIR-V for vulkan-hlsl
# (shaders_hlsl/CMakeLists.txt) and to DXBC for Direct3D 11 (backend_d3d11/CMakeLists.txt).
set(FLUID_HLSL_SHADERS
    grid_clear.hlsl grid_count.hlsl scan_local.hlsl scan_blocks.hlsl scan_add.hlsl
    grid_scatter.hlsl density.hlsl forces.hlsl timestep.hlsl integrate.hlsl wall_collision.hlsl
    terrain_collision.hlsl
    density_terrain=density.hlsl:FLUID_TERRAIN_SHARE
    forces_terrain=forces.hlsl:FLUID_TERRAIN_SHARE
    forces_inviscid=forces.hlsl:FLUID_INVISCID
    forces_terrain_inviscid=forces.hlsl:FLUID_TERRAIN_SHARE,FLUID_INVISCID
    surface_clear.hlsl surface_mark.hlsl surface_scan_local.hlsl surface_scan_blocks.hlsl surface_scan_add.hlsl
    surface_compact.hlsl surface_field.hlsl surface_classify.hlsl surface_generate.hlsl
    surface_points.vs.hlsl surface_geometry.gs.hlsl)

# fluid_shader_entry(<entry> <stem var> <file var> <defines var>): one entry of a shader table
# taken apart; the defines as a list of NAME=1.
function(fluid_shader_entry entry stem_var file_var defines_var)
  set(defines)
  if(entry MATCHES "^([a-z0-9_]+)=([^:]+):(.+)$")
    set(stem ${CMAKE_MATCH_1})
    set(file ${CMAKE_MATCH_2})
    string(REPLACE "," ";" names "${CMAKE_MATCH_3}")
    foreach(n IN LISTS names)
      list(APPEND defines ${n}=1)
    endforeach()
  elseif(entry MATCHES "^([a-z0-9_]+)\\.")
    set(stem ${CMAKE_MATCH_1})
    set(file ${entry})
  else()
    message(FATAL_ERROR "shader table: '${entry}' is neither <file> nor <stem>=<file>:<DEFINE>[,...]")
  endif()
  set(${stem_var} ${stem} PARENT_SCOPE)
  set(${file_var} ${file} PARENT_SCOPE)
  set(${defines_var} ${defines} PARENT_SCOPE)
endfunction()

# fluid_hlsl_stage(<file> <var>): the stage of an HLSL entry point from its name: vs, gs or cs
# (the DXBC profile is <stage>_5_0).
function(fluid_hlsl_stage file var)
  if(file MATCHES "\\.vs\\.hlsl$")
    set(${var} vs PARENT_SCOPE)
  elseif(file MATCHES "\\.gs\\.hlsl$")
    set(${var} gs PARENT_SCOPE)
  else()
    set(${var} cs PARENT_SCOPE)
  endif()
endfunction()
