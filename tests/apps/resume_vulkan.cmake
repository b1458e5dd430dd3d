# resume_vulkan.cmake: a Vulkan run stopped at step 123 and resumed with `fluidsim run --resume`
# writes the outputs an uninterrupted Vulkan run writes: the same files, the same steps and times
# in stats.csv, and `fluidsim compare` finds the same simulation at every output. (The state is
# the device's floats, restored exactly, and a run is bit-reproducible on one device, so the
# files are expected to be the same bytes too: the test says whether they are, and fails only on
# the above.) Run by tests/CMakeLists.txt with -DFLUIDSIM=... -DSCENE=... -DOUT=...
include(${CMAKE_CURRENT_LIST_DIR}/run_checked.cmake)
# The step and time columns of stats.csv.
function(steps_and_times csv var)
  file(STRINGS ${csv} lines)
  set(cols)
  foreach(line IN LISTS lines)
    string(REGEX MATCH "^[^,]+,[^,]+" st "${line}")
    list(APPEND cols "${st}")
  endforeach()
  set(${var} "${cols}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${OUT})
set(run ${FLUIDSIM} run ${SCENE} --backend vulkan --validation)
run_checked(0 "resume_small: vulkan .* 400 steps" ${run} --out ${OUT}/whole)
run_checked(0 " 123 steps" ${run} --steps 123 --out ${OUT}/resumed)
run_checked(0 "resumed from the checkpoint at step 123.* 400 steps" ${run} --resume ${OUT}/resumed)
file(GLOB files RELATIVE ${OUT}/whole ${OUT}/whole/*.ply ${OUT}/whole/*.obj ${OUT}/whole/*.vtp ${OUT}/whole/*.pvd)
file(GLOB others RELATIVE ${OUT}/resumed ${OUT}/resumed/*.ply ${OUT}/resumed/*.obj ${OUT}/resumed/*.vtp
     ${OUT}/resumed/*.pvd)
if(NOT "${files}" STREQUAL "${others}")
  message(FATAL_ERROR "the resumed run wrote other files than the whole run")
endif()
steps_and_times(${OUT}/whole/stats.csv a)
steps_and_times(${OUT}/resumed/stats.csv b)
if(NOT "${a}" STREQUAL "${b}")
  message(FATAL_ERROR "stats.csv's steps and times differ:\n${a}\n${b}")
endif()
run_checked(0 "compare: vulkan agrees with vulkan at all 81 outputs" ${FLUIDSIM} compare ${SCENE} ${OUT}/whole
            ${OUT}/resumed)
set(differ 0)
foreach(f IN LISTS files ITEMS stats.csv)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/whole/${f} ${OUT}/resumed/${f} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    math(EXPR differ "${differ} + 1")
  endif()
endforeach()
list(LENGTH files n)
message("resume on vulkan: ${differ} of ${n} output files (and stats.csv) differ in their bytes from the whole run's")
