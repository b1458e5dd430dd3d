# The shader table: one entry per compiled shader, made from the plan's list of shaders
# (core/include/fluid/shaders.def, where a shader is added: one line), as
#   <file>                              the stem is the file's name up to its first dot
#   <stem>=<file>:<DEFINE>[,<DEFINE>]   a variant: <file> compiled with each DEFINE set to 1
# The stage follows the file name (.hlsl compute, .vs.hlsl vertex, .gs.hlsl geometry; GLSL:
# .vert, .geom, .frag). FLUID_HLSL_SHADERS is compiled to SPIR-V for Vulkan
# (shaders_hlsl/CMakeLists.txt) and to DXBC for Direct3D 11 (backend_d3d11/CMakeLists.txt).
set(_fluid_shaders_def ${CMAKE_CURRENT_LIST_DIR}/../core/include/fluid/shaders.def)
if(NOT CMAKE_SCRIPT_MODE_FILE)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_fluid_shaders_def})  # configure again when it changes
endif()
file(STRINGS ${_fluid_shaders_def} _fluid_shader_lines REGEX "^FLUID_SHADER\\(")
set(FLUID_HLSL_SHADERS)
foreach(line IN LISTS _fluid_shader_lines)
  if(NOT line MATCHES "^FLUID_SHADER\\([A-Za-z0-9]+, ([a-z0-9_]+), ([-a-z0-9_.]+), ([-A-Z0-9_|]+)\\)$")
    message(FATAL_ERROR "core/include/fluid/shaders.def: cannot read '${line}' (FLUID_SHADER(Id, stem, file, defines))")
  endif()
  set(_stem ${CMAKE_MATCH_1})
  set(_file ${CMAKE_MATCH_2})
  set(_defines ${CMAKE_MATCH_3})
  if(_file STREQUAL "-")
    continue()  # no HLSL source (the drawn route's GLSL fragment stage)
  endif()
  if(_defines STREQUAL "-")
    if(NOT _file MATCHES "^${_stem}\\.")
      message(FATAL_ERROR "core/include/fluid/shaders.def: ${_stem} without defines must be compiled from ${_stem}.*, not ${_file}")
    endif()
    list(APPEND FLUID_HLSL_SHADERS ${_file})
  else()
    string(REPLACE "|" "," _defines "${_defines}")
    list(APPEND FLUID_HLSL_SHADERS "${_stem}=${_file}:${_defines}")
  endif()
endforeach()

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
