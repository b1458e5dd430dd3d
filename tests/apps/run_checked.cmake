# run_checked(EXPECT_RC PATTERN COMMAND...): runs the command, prints its output, and fails the
# CTest script unless it exits EXPECT_RC and its output matches PATTERN. Included by the test
# scripts that drive fluidsim (compare_runs, resume_runs, resume_vulkan).
function(run_checked expect_rc pattern)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${out}${err}")
  if(NOT rc EQUAL expect_rc)
    message(FATAL_ERROR "exit ${rc}, expected ${expect_rc}: ${ARGN}")
  endif()
  if(NOT "${out}${err}" MATCHES "${pattern}")
    message(FATAL_ERROR "the output does not match /${pattern}/: ${ARGN}")
  endif()
endfunction()
