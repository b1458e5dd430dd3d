# resume_runs.cmake: runs that stop (at a step or time limit, or killed with SIGKILL at several
# moments) and are resumed with `fluidsim run --resume` write the same bytes as one that ran
# through, and a killed run leaves no file a reader would take for complete and is not.
# Run by tests/CMakeLists.txt with -DFLUIDSIM=... -DSCENE=... -DOTHER_SCENE=... -DFOREIGN_SCENE=...
# -DOUT=... -DPYTHON=... (python3, for check_outputs.py) -DTIMEOUT=... (coreutils timeout)
# -DTRUNCATE=... (coreutils truncate) -DCHECKER=.../check_outputs.py, on the CPU reference:
#   1. SCENE whole; check_outputs.py on its folder;
#   2. stopped by --steps 123 (between two outputs) and by --time 0.0613, each resumed;
#   3. killed at 0.1 ... 0.7 s with SIGKILL (timeout -s KILL): check_outputs.py on what it left,
#      then resumed (a run killed before its first checkpoint: --resume exits 6, run afresh);
#   and every later output (PLY, OBJ, VTP, the .pvd indexes, stats.csv) byte for byte run 1's;
#   4. the errors of --resume, each exit 6 with its message: a checkpoint past --steps, of
#      another scene, of another version of the scene, truncated, corrupt.
include(${CMAKE_CURRENT_LIST_DIR}/run_checked.cmake)
function(check_outputs dir)
  run_checked(0 "check_outputs: .*: complete" ${PYTHON} ${CHECKER} ${dir})
endfunction()
# Every output file of `a` is in `b` with the same bytes, and `b` has no other numbered output.
function(same_outputs a b)
  file(GLOB files RELATIVE ${a} ${a}/*.ply ${a}/*.obj ${a}/*.vtp ${a}/*.pvd ${a}/stats.csv)
  file(GLOB others RELATIVE ${b} ${b}/*.ply ${b}/*.obj ${b}/*.vtp ${b}/*.pvd ${b}/stats.csv)
  list(LENGTH files n)
  list(LENGTH others m)
  if(n LESS 100 OR NOT n EQUAL m)
    message(FATAL_ERROR "${a} has ${n} output files, ${b} ${m}")
  endif()
  foreach(f IN LISTS files)  # (hashed in this process: no command per file)
    if(NOT EXISTS ${b}/${f})
      message(FATAL_ERROR "${b}/${f} is missing")
    endif()
    file(SHA256 ${a}/${f} ha)
    file(SHA256 ${b}/${f} hb)
    if(NOT ha STREQUAL hb)
      message(FATAL_ERROR "${b}/${f} differs from ${a}/${f}")
    endif()
  endforeach()
  message("${b}: ${n} files, byte for byte those of ${a}")
endfunction()

file(REMOVE_RECURSE ${OUT})
set(run ${FLUIDSIM} run ${SCENE} --backend cpu)
run_checked(0 "resume_small: cpu .* 400 steps" ${run} --out ${OUT}/whole)
check_outputs(${OUT}/whole)

# 2. Stopped by a limit, then resumed to the scene's end.
run_checked(0 " 123 steps" ${run} --steps 123 --out ${OUT}/steps)
run_checked(0 "resumed from the checkpoint at step 123.* 400 steps" ${run} --resume ${OUT}/steps)
same_outputs(${OUT}/whole ${OUT}/steps)
run_checked(0 "" ${run} --time 0.0613 --out ${OUT}/time)
run_checked(0 "resumed from the checkpoint at step 123.* 400 steps" ${run} --resume ${OUT}/time)
same_outputs(${OUT}/whole ${OUT}/time)

# 3. Killed at several moments.
foreach(t 0.1 0.25 0.4 0.55 0.7)
  set(dir ${OUT}/killed_${t})
  execute_process(COMMAND ${TIMEOUT} -s KILL ${t} ${run} --out ${dir} RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  message("killed at ${t} s: exit ${rc}")
  if(EXISTS ${dir})
    check_outputs(${dir})
  endif()
  if(EXISTS ${dir}/checkpoint.bin)
    run_checked(0 "resumed from the checkpoint at step [0-9]+.* 400 steps" ${run} --resume ${dir})
  else()
    run_checked(6 "cannot resume: no checkpoint in" ${run} --resume ${dir})
    run_checked(0 "" ${run} --out ${dir})
  endif()
  same_outputs(${OUT}/whole ${dir})
endforeach()

# 4. What --resume refuses (exit 6, the folder left as it was).
set(stopped ${OUT}/steps_stopped)
run_checked(0 " 123 steps" ${run} --steps 123 --out ${stopped})
run_checked(6 "cannot resume: checkpoint .* is at step 123, past the 100 steps asked for" ${run} --steps 100
            --resume ${stopped})
run_checked(6 "checkpoint .* is of scene 'resume_small', not 'backend_compare'" ${FLUIDSIM} run ${FOREIGN_SCENE}
            --backend cpu --resume ${stopped})
run_checked(6 "checkpoint .* is of another version of scene 'resume_small'" ${FLUIDSIM} run ${OTHER_SCENE}
            --backend cpu --resume ${stopped})
file(MAKE_DIRECTORY ${OUT}/empty)
run_checked(6 "cannot resume: no checkpoint in .*empty" ${run} --resume ${OUT}/empty)
foreach(damage truncated corrupt foreign)
  file(COPY ${stopped}/ DESTINATION ${OUT}/${damage})
endforeach()
execute_process(COMMAND ${TRUNCATE} -s 5000 ${OUT}/truncated/checkpoint.bin)
run_checked(6 "checkpoint .* is truncated: 4972 bytes of payload, its header says" ${run} --resume ${OUT}/truncated)
execute_process(COMMAND ${PYTHON} -c "f = open('${OUT}/corrupt/checkpoint.bin', 'r+b'); f.seek(4000); f.write(b'oops')")
run_checked(6 "checkpoint .* is corrupt: its checksum does not match" ${run} --resume ${OUT}/corrupt)
file(WRITE ${OUT}/foreign/checkpoint.bin "step,time\n")
run_checked(6 "is not a fluid checkpoint" ${run} --resume ${OUT}/foreign)
# The refused folders are as they were.
same_outputs(${stopped} ${OUT}/truncated)
