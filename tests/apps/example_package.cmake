# cmake -DBUILD=dir -DSOURCE=dir -DGENERATOR=gen -DXVFB=xvfb-run -DCHECK=png_check -DOUT=dir -P example_package.cmake
#
# The library as a host program uses it: installs this build into OUT/prefix (cmake --install),
# configures and builds examples/ against that prefix alone (find_package(fluid)), checks that
# the example's build names no include folder of the source tree, then runs liquid_window for
# a few frames in a virtual display with the validation layer on its own instance: it must exit
# 0 (3 means the layer printed a message), free everything the simulator allocated through its
# allocation callbacks, and write a screenshot that is not blank.
file(REMOVE_RECURSE "${OUT}")
file(MAKE_DIRECTORY "${OUT}")
set(prefix "${OUT}/prefix")
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} exited with ${rc}: ${ARGN}")
  endif()
  set(run_output "${out}${err}" PARENT_SCOPE)
endfunction()

run("cmake --install" ${CMAKE_COMMAND} --install "${BUILD}" --prefix "${prefix}")
foreach(f include/fluid/simulation.h include/fluid/vulkan_context.h include/fluid/vulkan_helpers.h include/fluid/camera.h
        lib/cmake/fluid/fluidConfig.cmake)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "the installed package lacks ${f}")
  endif()
endforeach()
run("configuring examples/" ${CMAKE_COMMAND} -S "${SOURCE}/examples" -B "${OUT}/build" -G "${GENERATOR}"
    -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=${prefix}")
run("building examples/" ${CMAKE_COMMAND} --build "${OUT}/build" --parallel 2)
# Built against the prefix: no include path into the source tree's core/, simulation/ or backends.
file(GLOB_RECURSE build_files "${OUT}/build/*.ninja" "${OUT}/build/*.make" "${OUT}/build/*flags.make")
foreach(f ${build_files})
  file(READ "${f}" text)
  foreach(dir core/include simulation/include backend_vulkan/include backend_vulkan/src render_vulkan/include)
    string(FIND "${text}" "${SOURCE}/${dir}" at)
    if(at GREATER -1)
      message(FATAL_ERROR "${f} names ${SOURCE}/${dir}: the example was not built against the installed package alone")
    endif()
  endforeach()
endforeach()

set(shot "${OUT}/liquid_window.png")
run("liquid_window" ${XVFB} -a "${OUT}/build/liquid_window/liquid_window" --frames 6 --validation --particles
    --screenshot "${shot}")
if(NOT run_output MATCHES "allocation callbacks: [1-9][0-9]* allocations by the simulator, peak [0-9]+ bytes, 0 still live")
  message(FATAL_ERROR "liquid_window did not report its allocation callbacks used and all freed")
endif()
if(run_output MATCHES "validation: ")
  message(FATAL_ERROR "the validation layer printed messages")
endif()
run("png_check" ${CHECK} "${shot}" 960 540)
