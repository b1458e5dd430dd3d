# fluid_embed_dxbc(TARGET <lib> FUNCTION <name> DIRECTORY <dir> SOURCES <entries...> INCLUDES <dirs...>)
#
# Compiles each entry of a shader table (shaders_hlsl/Shaders.cmake: a file under DIRECTORY, or a
# variant <stem>=<file>:<DEFINE>[,...]) to Shader Model 5 DXBC at build time and embeds all of
# them into a static library <lib> that defines
#   std::vector<fluid::EmbeddedDxbc> fluid::<name>()
# (stem, file, profile, the bytes; in table order). The profile follows the file name:
# <stem>.vs.hlsl vs_5_0, <stem>.gs.hlsl gs_5_0, any other <stem>.hlsl cs_5_0; entry point main;
# the define FLUID_D3D11=1 and the entry's own. No compiled blob is committed.
#
# The compiler (FLUID_HLSL_COMPILER):
#   * MSVC: the Windows SDK's fxc (/O3 /Gis: IEEE strictness, no reassociation), includes by /I;
#   * elsewhere (the mingw-w64 cross build on Debian): vkd3d-shader's vkd3d-compiler 2.1
#     (scripts/install_vkd3d.sh), which has no include path: the file is first flattened by the
#     C preprocessor (cpp -P -undef), with the same include folders and define.
# A shader that does not compile stops the build with the compiler's message naming the file.
#
# Run as a script (cmake -DFLUID_DXBC_MODE=compile|embed ... -P FluidDxbc.cmake) this file does
# one shader's steps; that is what the build runs, and what tests/CMakeLists.txt runs to check
# that a broken shader is reported.

if(CMAKE_SCRIPT_MODE_FILE AND DEFINED FLUID_DXBC_MODE)
  if(FLUID_DXBC_MODE STREQUAL "compile")
    # In: FLUID_DXBC_COMPILER, FLUID_DXBC_KIND (fxc|vkd3d), FLUID_DXBC_CPP, FLUID_DXBC_SOURCE,
    # FLUID_DXBC_PROFILE, FLUID_DXBC_INCLUDES, FLUID_DXBC_DEFINES (,-lists), FLUID_DXBC_OUT (the .dxbc).
    get_filename_component(name ${FLUID_DXBC_SOURCE} NAME)
    string(REPLACE "," ";" FLUID_DXBC_INCLUDES "${FLUID_DXBC_INCLUDES}")
    set(defines FLUID_D3D11=1)
    if(FLUID_DXBC_DEFINES)
      string(REPLACE "," ";" extra "${FLUID_DXBC_DEFINES}")
      list(APPEND defines ${extra})
      set(name "${name} with ${FLUID_DXBC_DEFINES}")
    endif()
    set(def_flags)
    foreach(d IN LISTS defines)
      if(FLUID_DXBC_KIND STREQUAL "fxc")
        list(APPEND def_flags /D ${d})
      else()
        list(APPEND def_flags -D${d})
      endif()
    endforeach()
    set(inc_flags)
    if(FLUID_DXBC_KIND STREQUAL "fxc")
      foreach(inc IN LISTS FLUID_DXBC_INCLUDES)
        list(APPEND inc_flags /I ${inc})
      endforeach()
      execute_process(
        COMMAND ${FLUID_DXBC_COMPILER} /nologo /T ${FLUID_DXBC_PROFILE} /E main ${def_flags} /O3 /Gis
                ${inc_flags} /Fo ${FLUID_DXBC_OUT} ${FLUID_DXBC_SOURCE}
        RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
    else()
      foreach(inc IN LISTS FLUID_DXBC_INCLUDES)
        list(APPEND inc_flags -I${inc})
      endforeach()
      set(flat ${FLUID_DXBC_OUT}.hlsl)
      execute_process(
        COMMAND ${FLUID_DXBC_CPP} -P -undef -x c ${def_flags} ${inc_flags} ${FLUID_DXBC_SOURCE} -o ${flat}
        RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
      if(rc EQUAL 0)
        # Messages point into the flattened file (kept beside the blob, with the disassembly).
        execute_process(
          COMMAND ${FLUID_DXBC_COMPILER} -x hlsl -p ${FLUID_DXBC_PROFILE} -e main -b dxbc-tpf -o ${FLUID_DXBC_OUT} ${flat}
          RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
        if(rc EQUAL 0)
          execute_process(
            COMMAND ${FLUID_DXBC_COMPILER} -x dxbc-tpf -b d3d-asm -o ${FLUID_DXBC_OUT}.asm ${FLUID_DXBC_OUT}
            RESULT_VARIABLE asm_rc OUTPUT_QUIET ERROR_QUIET)
        endif()
      endif()
    endif()
    if(NOT rc EQUAL 0)
      file(REMOVE ${FLUID_DXBC_OUT})
      message(FATAL_ERROR "HLSL shader ${name} (${FLUID_DXBC_PROFILE}) does not compile to DXBC with "
                          "${FLUID_DXBC_COMPILER}:\n${out}")
    endif()
    if(NOT EXISTS ${FLUID_DXBC_OUT})
      message(FATAL_ERROR "HLSL shader ${name} (${FLUID_DXBC_PROFILE}): the compiler wrote no ${FLUID_DXBC_OUT}")
    endif()
    file(READ ${FLUID_DXBC_OUT} magic LIMIT 4 HEX)
    if(NOT magic STREQUAL "44584243")  # "DXBC"
      message(FATAL_ERROR "HLSL shader ${name}: ${FLUID_DXBC_OUT} is not a DXBC container")
    endif()
    return()
  elseif(FLUID_DXBC_MODE STREQUAL "embed")
    # In: FLUID_DXBC_FUNCTION, FLUID_DXBC_STEMS, FLUID_DXBC_FILES, FLUID_DXBC_PROFILES,
    # FLUID_DXBC_BLOBS (,-lists), FLUID_DXBC_OUT.
    foreach(v STEMS FILES PROFILES BLOBS)
      string(REPLACE "," ";" FLUID_DXBC_${v} "${FLUID_DXBC_${v}}")
    endforeach()
    set(arrays "")
    set(entries "")
    set(i 0)
    foreach(stem IN LISTS FLUID_DXBC_STEMS)
      list(GET FLUID_DXBC_FILES ${i} name)
      list(GET FLUID_DXBC_PROFILES ${i} profile)
      list(GET FLUID_DXBC_BLOBS ${i} blob)
      file(READ ${blob} hex HEX)
      string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
      string(REPEAT "0x[0-9a-f][0-9a-f]," 24 line)
      string(REGEX REPLACE "(${line})" "\\1\n    " bytes "${bytes}")
      string(APPEND arrays "// ${stem}: ${name}, ${profile}\nconst unsigned char dxbc_${i}[] = {\n    ${bytes}};\n")
      string(APPEND entries "      {\"${stem}\", \"${name}\", \"${profile}\", {dxbc_${i}, sizeof(dxbc_${i})}},\n")
      math(EXPR i "${i} + 1")
    endforeach()
    file(WRITE ${FLUID_DXBC_OUT}.tmp
"// Generated by cmake/FluidDxbc.cmake: ${i} shaders compiled to DXBC at build time.
#include \"fluid/dxbc.h\"

namespace fluid {
namespace {
${arrays}}  // namespace

std::vector<EmbeddedDxbc> ${FLUID_DXBC_FUNCTION}() {
  return {
${entries}  };
}
}  // namespace fluid
")
    file(COPY_FILE ${FLUID_DXBC_OUT}.tmp ${FLUID_DXBC_OUT} ONLY_IF_DIFFERENT)
    file(REMOVE ${FLUID_DXBC_OUT}.tmp)
    return()
  endif()
  message(FATAL_ERROR "FluidDxbc.cmake: FLUID_DXBC_MODE is compile or embed")
endif()

set(FLUID_DXBC_SCRIPT ${CMAKE_CURRENT_LIST_FILE})
include(${CMAKE_CURRENT_LIST_DIR}/../shaders_hlsl/Shaders.cmake)  # fluid_hlsl_stage

# The compiler, found once.
if(MSVC)
  set(FLUID_HLSL_COMPILER_KIND fxc)
  # fxc is on PATH in a Visual Studio developer prompt; else in the Windows SDK's bin folder.
  set(_pf86 "ProgramFiles(x86)")  # (a name CMake's $ENV{} cannot spell directly)
  set(_kits "$ENV{${_pf86}}/Windows Kits/10/bin")
  set(_sdk_bins)
  if(CMAKE_VS_WINDOWS_TARGET_PLATFORM_VERSION)
    list(APPEND _sdk_bins "${_kits}/${CMAKE_VS_WINDOWS_TARGET_PLATFORM_VERSION}/x64")
  endif()
  file(GLOB _sdk_globbed "${_kits}/10.*/x64")
  list(SORT _sdk_globbed ORDER DESCENDING)
  find_program(FLUID_HLSL_COMPILER fxc HINTS "$ENV{WindowsSdkVerBinPath}/x64" ${_sdk_bins} ${_sdk_globbed})
  set(_hint "fxc.exe comes with the Windows SDK (Visual Studio's 'Desktop development with C++')")
else()
  set(FLUID_HLSL_COMPILER_KIND vkd3d)
  find_program(FLUID_HLSL_COMPILER vkd3d-compiler HINTS ${CMAKE_SOURCE_DIR}/.deps/vkd3d NO_CMAKE_FIND_ROOT_PATH)
  find_program(FLUID_HLSL_CPP cpp NO_CMAKE_FIND_ROOT_PATH)
  if(NOT FLUID_HLSL_CPP)
    message(FATAL_ERROR "the DXBC build flattens HLSL with the C preprocessor 'cpp' (package cpp)")
  endif()
  set(_hint "run scripts/install_vkd3d.sh (vkd3d-compiler 2.1 into .deps/vkd3d), or set FLUID_HLSL_COMPILER")
endif()
if(NOT FLUID_HLSL_COMPILER)
  message(FATAL_ERROR "no HLSL to DXBC compiler for the Direct3D 11 shaders: ${_hint}")
endif()
message(STATUS "HLSL to DXBC: ${FLUID_HLSL_COMPILER} (${FLUID_HLSL_COMPILER_KIND})")

function(fluid_embed_dxbc)
  cmake_parse_arguments(ARG "" "TARGET;FUNCTION;DIRECTORY" "SOURCES;INCLUDES" ${ARGN})
  set(out_dir ${CMAKE_CURRENT_BINARY_DIR}/${ARG_TARGET})
  file(MAKE_DIRECTORY ${out_dir})
  string(REPLACE ";" "," includes "${ARG_INCLUDES}")
  file(GLOB_RECURSE deps CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/core/include/fluid/interop.h ${FLUID_GENERATED_INCLUDE}/fluid/slots.h ${ARG_DIRECTORY}/*.hlsli)
  set(stems)
  set(files)
  set(profiles)
  set(blobs)
  foreach(entry IN LISTS ARG_SOURCES)
    fluid_shader_entry(${entry} stem src defines)
    string(REPLACE ";" "," defines "${defines}")
    set(with "")
    if(defines)
      set(with " with ${defines}")
    endif()
    fluid_hlsl_stage(${src} stage)
    set(profile ${stage}_5_0)
    set(blob ${out_dir}/${stem}.${stage}.dxbc)
    add_custom_command(
      OUTPUT ${blob}
      COMMAND ${CMAKE_COMMAND} -DFLUID_DXBC_MODE=compile -DFLUID_DXBC_COMPILER=${FLUID_HLSL_COMPILER}
              -DFLUID_DXBC_KIND=${FLUID_HLSL_COMPILER_KIND} -DFLUID_DXBC_CPP=${FLUID_HLSL_CPP}
              -DFLUID_DXBC_SOURCE=${ARG_DIRECTORY}/${src} -DFLUID_DXBC_PROFILE=${profile}
              -DFLUID_DXBC_INCLUDES=${includes} -DFLUID_DXBC_DEFINES=${defines} -DFLUID_DXBC_OUT=${blob}
              -P ${FLUID_DXBC_SCRIPT}
      DEPENDS ${ARG_DIRECTORY}/${src} ${deps} ${FLUID_DXBC_SCRIPT}
      COMMENT "DXBC: ${stem} (${src}${with}, ${profile})"
      VERBATIM)
    list(APPEND stems ${stem})
    list(APPEND files ${src})
    list(APPEND profiles ${profile})
    list(APPEND blobs ${blob})
  endforeach()
  set(table ${out_dir}/${ARG_TARGET}.cpp)
  # Lists travel to the script comma-separated (a ';' would split the command's arguments).
  set(blob_files ${blobs})
  foreach(v stems files profiles blobs)
    string(REPLACE ";" "," ${v} "${${v}}")
  endforeach()
  add_custom_command(
    OUTPUT ${table}
    COMMAND ${CMAKE_COMMAND} -DFLUID_DXBC_MODE=embed -DFLUID_DXBC_FUNCTION=${ARG_FUNCTION}
            -DFLUID_DXBC_STEMS=${stems} -DFLUID_DXBC_FILES=${files} -DFLUID_DXBC_PROFILES=${profiles}
            -DFLUID_DXBC_BLOBS=${blobs} -DFLUID_DXBC_OUT=${table} -P ${FLUID_DXBC_SCRIPT}
    DEPENDS ${blob_files} ${FLUID_DXBC_SCRIPT}
    COMMENT "Embedding the DXBC of ${ARG_TARGET}"
    VERBATIM)
  add_library(${ARG_TARGET} STATIC ${table})
  # fluid/dxbc.h: the source tree's while building; an installed package has it in its own include folder.
  target_include_directories(${ARG_TARGET} PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/backend_d3d11/include>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endfunction()
