# cmake -DGLSLANG=... -DTOOL=... -DSOURCE=x.hlsl -DINCLUDES=a,b -DOUT=dir -DSTEM=density
#       -DWANT_CODE=0|1 [-DWANT=regex] -P shader_bindings_check.cmake
# Compiles SOURCE as the build compiles a shader (for Vulkan, and with FLUID_D3D11 for its UAV
# registers), runs the bindings table's build tool on it as shader STEM, and passes only if the
# tool exits with WANT_CODE and its message matches WANT.
string(REPLACE "," ";" includes "${INCLUDES}")
set(inc_flags)
foreach(inc IN LISTS includes)
  list(APPEND inc_flags -I${inc})
endforeach()
file(MAKE_DIRECTORY ${OUT})
get_filename_component(name ${SOURCE} NAME_WE)
set(flags -V --target-env vulkan1.1 -D -Od -S comp -e main --hlsl-iomap --shift-sampler-binding 29 ${inc_flags})
execute_process(COMMAND ${GLSLANG} ${flags} ${SOURCE} -o ${OUT}/${name}.spv RESULT_VARIABLE rc OUTPUT_VARIABLE log ERROR_VARIABLE log)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${SOURCE} does not compile: ${log}")
endif()
execute_process(COMMAND ${GLSLANG} ${flags} -DFLUID_D3D11=1 ${SOURCE} -o ${OUT}/${name}.d3d11.spv RESULT_VARIABLE rc
                OUTPUT_VARIABLE log ERROR_VARIABLE log)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${SOURCE} does not compile with FLUID_D3D11: ${log}")
endif()
execute_process(COMMAND ${TOOL} ${OUT}/${name}_bindings.cpp ${STEM}=${OUT}/${name}.spv,${OUT}/${name}.d3d11.spv
                RESULT_VARIABLE rc OUTPUT_VARIABLE log ERROR_VARIABLE log)
message("${log}")
if(NOT rc EQUAL WANT_CODE)
  message(FATAL_ERROR "the bindings tool exited ${rc} for ${SOURCE}, expected ${WANT_CODE}")
endif()
if(DEFINED WANT AND NOT log MATCHES "${WANT}")
  message(FATAL_ERROR "the bindings tool's message does not match /${WANT}/")
endif()
if(WANT_CODE EQUAL 0)
  file(READ ${OUT}/${name}_bindings.cpp table)
  if(NOT table MATCHES "case ShaderId::${ID}: return \\{128, k_${STEM}\\}")
    message(FATAL_ERROR "the table has no entry for ${STEM} with its group size: ${table}")
  endif()
endif()
