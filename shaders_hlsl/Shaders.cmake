# The HLSL entry points: one file per shader (ShaderId, fluid::shader_stem), the stage in the
# name (.hlsl compute, .vs.hlsl vertex, .gs.hlsl geometry). Compiled to SPIR-V for vulkan-hlsl
# (shaders_hlsl/CMakeLists.txt) and to DXBC for Direct3D 11 (backend_d3d11/CMakeLists.txt).
set(FLUID_HLSL_SHADERS
    grid_clear.hlsl grid_count.hlsl scan_local.hlsl scan_blocks.hlsl scan_add.hlsl
    grid_scatter.hlsl density.hlsl forces.hlsl timestep.hlsl integrate.hlsl wall_collision.hlsl
    terrain_collision.hlsl density_terrain.hlsl forces_terrain.hlsl forces_inviscid.hlsl forces_terrain_inviscid.hlsl
    surface_clear.hlsl surface_mark.hlsl surface_scan_local.hlsl surface_scan_blocks.hlsl surface_scan_add.hlsl
    surface_compact.hlsl surface_field.hlsl surface_classify.hlsl surface_generate.hlsl
    surface_points.vs.hlsl surface_geometry.gs.hlsl)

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
