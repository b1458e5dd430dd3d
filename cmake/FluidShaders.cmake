# fluid_embed_spirv(TARGET <lib> NAMESPACE <c++ function> SOURCES <entries...> [HLSL] [BY_NAME])
#
# Compiles each shader to SPIR-V at build time with glslangValidator, validates it with
# spirv-val, and embeds all of them into a static library <lib> that defines
#   std::span<const std::uint32_t> <function>(fluid::ShaderId)
# looking shaders up by stem (fluid::shader_stem). SOURCES are shader-table entries: a file, or a
# variant <stem>=<file>:<DEFINE>[,...] (shaders_hlsl/Shaders.cmake, fluid_shader_entry). No
# compiled blob is ever committed.
# BY_NAME defines <function>(std::string_view stem) instead, for shaders outside the ShaderId
# table (the graphics stages: the stage follows the file extension, e.g. .vert).
# HLSL compiles with glslang's HLSL front end (entry point main, register N -> binding N); the
# stage follows the file name: .hlsl compute, .vs.hlsl vertex, .gs.hlsl geometry.
include(${CMAKE_CURRENT_LIST_DIR}/../shaders_hlsl/Shaders.cmake)  # fluid_hlsl_stage
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
find_program(SPIRV_VAL spirv-val REQUIRED)
# HLSL sampler registers are numbered from FLUID_SAMPLER_SLOT_BASE (interop.h: Direct3D 11 has 16
# of them); glslang adds the base back, so that a sampler's SPIR-V binding is its slot.
file(STRINGS ${CMAKE_SOURCE_DIR}/core/include/fluid/interop.h _fluid_sampler_base
     REGEX "^#define FLUID_SAMPLER_SLOT_BASE [0-9]+")
string(REGEX REPLACE "^#define FLUID_SAMPLER_SLOT_BASE ([0-9]+).*" "\\1" FLUID_SAMPLER_SLOT_BASE "${_fluid_sampler_base}")
if(NOT FLUID_SAMPLER_SLOT_BASE MATCHES "^[0-9]+$")
  message(FATAL_ERROR "core/include/fluid/interop.h defines no FLUID_SAMPLER_SLOT_BASE")
endif()

function(fluid_embed_spirv)
  cmake_parse_arguments(ARG "HLSL;BY_NAME" "TARGET;FUNCTION" "SOURCES;INCLUDES" ${ARGN})
  set(out_dir ${CMAKE_CURRENT_BINARY_DIR}/spirv)
  file(MAKE_DIRECTORY ${out_dir})
  set(headers)
  set(reflect)
  set(reflect_deps)
  set(entries)
  set(includes)
  set(inc_flags)
  foreach(inc ${ARG_INCLUDES})
    list(APPEND inc_flags -I${inc})
  endforeach()
  file(GLOB_RECURSE shader_deps CONFIGURE_DEPENDS
       ${CMAKE_SOURCE_DIR}/core/include/fluid/interop.h ${FLUID_GENERATED_INCLUDE}/fluid/slots.h
       ${CMAKE_CURRENT_SOURCE_DIR}/*.glsl ${CMAKE_CURRENT_SOURCE_DIR}/*.hlsli)
  foreach(entry ${ARG_SOURCES})
    # <file>, or a variant <stem>=<file>:<DEFINE>[,...] (shaders_hlsl/Shaders.cmake).
    fluid_shader_entry(${entry} stem src defines)
    set(def_flags)
    foreach(d IN LISTS defines)
      list(APPEND def_flags -D${d})
    endforeach()
    set(spv ${out_dir}/${stem}.spv)
    set(hdr ${out_dir}/${stem}.h)
    if(ARG_HLSL)
      # The stage follows the file name: <stem>.hlsl compute, <stem>.vs.hlsl vertex,
      # <stem>.gs.hlsl geometry; the stem stays the ShaderId's.
      fluid_hlsl_stage(${src} hlsl_stage)
      set(stage_vs vert)
      set(stage_gs geom)
      set(stage_cs comp)
      set(stage ${stage_${hlsl_stage}})
      # -Od: for HLSL glslangValidator otherwise runs spirv-opt's legalisation and optimisation,
      # whose folding turns x / 9.0 into x * 0.111111112 (not the same float); the GLSL path is
      # never optimised. spirv-val below still checks that the unoptimised module is legal.
      set(lang_flags -D -Od -S ${stage} -e main --hlsl-iomap --shift-sampler-binding ${FLUID_SAMPLER_SLOT_BASE})
    else()
      set(lang_flags)
    endif()
    add_custom_command(
      OUTPUT ${spv} ${hdr}
      COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.1 ${lang_flags} ${inc_flags} ${def_flags}
              ${CMAKE_CURRENT_SOURCE_DIR}/${src} -o ${spv}
      COMMAND ${SPIRV_VAL} --target-env vulkan1.1 ${spv}
      COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.1 ${lang_flags} ${inc_flags} ${def_flags}
              --vn spirv_${stem} ${CMAKE_CURRENT_SOURCE_DIR}/${src} -o ${hdr}
      DEPENDS ${src} ${shader_deps}
      COMMENT "SPIR-V: ${stem} (${src} ${defines})"
      VERBATIM)
    if(ARG_HLSL)
      # The same source as Direct3D 11 compiles it (FLUID_D3D11: a read-write buffer at its UAV
      # register, common.hlsli), for the bindings table only (tools/shader_bindings): never run.
      set(d3d ${out_dir}/${stem}.d3d11.spv)
      add_custom_command(
        OUTPUT ${d3d}
        COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.1 ${lang_flags} ${inc_flags} ${def_flags} -DFLUID_D3D11=1
                ${CMAKE_CURRENT_SOURCE_DIR}/${src} -o ${d3d}
        DEPENDS ${src} ${shader_deps}
        COMMENT "SPIR-V (Direct3D 11 registers, for the bindings table): ${stem}"
        VERBATIM)
      list(APPEND reflect "${stem}=${spv},${d3d}")
      list(APPEND reflect_deps ${spv} ${d3d})
    endif()
    list(APPEND headers ${hdr})
    string(APPEND includes "#include \"${stem}.h\"\n")
    string(APPEND entries "    {\"${stem}\", {spirv_${stem}, sizeof(spirv_${stem}) / sizeof(spirv_${stem}[0])}},\n")
  endforeach()
  set(table ${out_dir}/${ARG_TARGET}_table.cpp)
  if(ARG_BY_NAME)
    file(WRITE ${table}.in
"// Generated by cmake/FluidShaders.cmake: the embedded SPIR-V of ${ARG_TARGET}.
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
${includes}
namespace fluid {
std::span<const std::uint32_t> ${ARG_FUNCTION}(std::string_view stem) {
  struct Entry { std::string_view stem; std::span<const std::uint32_t> code; };
  static const Entry table[] = {
${entries}  };
  for (const Entry& e : table)
    if (e.stem == stem) return e.code;
  throw std::runtime_error(\"no embedded SPIR-V for shader '\" + std::string(stem) + \"' in ${ARG_TARGET}\");
}
}  // namespace fluid
")
  else()
  file(WRITE ${table}.in
"// Generated by cmake/FluidShaders.cmake: the embedded SPIR-V of ${ARG_TARGET}.
#include \"fluid/plan.h\"
#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
${includes}
namespace fluid {
std::span<const std::uint32_t> ${ARG_FUNCTION}(ShaderId id) {
  struct Entry { const char* stem; std::span<const std::uint32_t> code; };
  static const Entry table[] = {
${entries}  };
  const char* want = shader_stem(id);
  for (const Entry& e : table)
    if (std::strcmp(e.stem, want) == 0) return e.code;
  throw std::runtime_error(std::string(\"no embedded SPIR-V for shader '\") + want + \"' in ${ARG_TARGET}\");
}
}  // namespace fluid
")
  endif()
  configure_file(${table}.in ${table} COPYONLY)
  add_library(${ARG_TARGET} STATIC ${table} ${headers})
  target_include_directories(${ARG_TARGET} PRIVATE ${out_dir})
  target_link_libraries(${ARG_TARGET} PUBLIC fluid_core)
  set(${ARG_TARGET}_REFLECT ${reflect} PARENT_SCOPE)            # STEM=VULKAN.spv,D3D11.spv for tools/shader_bindings
  set(${ARG_TARGET}_REFLECT_DEPENDS ${reflect_deps} PARENT_SCOPE)
endfunction()
