# compare_runs.cmake: `fluidsim compare` holds two runs of one scene against each other; run by
# tests/CMakeLists.txt with -DFLUIDSIM=... -DSCENE=... -DOTHER_SCENE=... -DOUT=... -DBACKEND=...
#   1. SCENE on cpu and on BACKEND, 100 fixed steps: compare exits 0 and says they agree;
#   2. SCENE on cpu against OTHER_SCENE (other physics) on cpu: compare exits 5 and says where;
#   3. runs of different lengths: compare exits 4, naming the outputs' counts;
#   4. a run of another scene (its summary.json's name): compare exits 4, naming it.
include(${CMAKE_CURRENT_LIST_DIR}/run_checked.cmake)
file(REMOVE_RECURSE ${OUT})
run_checked(0 "" ${FLUIDSIM} run ${SCENE} --backend cpu --steps 100 --out ${OUT}/cpu)
run_checked(0 "" ${FLUIDSIM} run ${SCENE} --backend ${BACKEND} --steps 100 --out ${OUT}/other)
run_checked(0 "compare: [a-z0-9-]+ agrees with cpu at all 3 outputs" ${FLUIDSIM} compare ${SCENE} ${OUT}/cpu ${OUT}/other)
run_checked(0 "" ${FLUIDSIM} run ${OTHER_SCENE} --backend cpu --steps 100 --out ${OUT}/other_physics)
run_checked(5 "\\*\\*differs\\*\\*.*compare: cpu and cpu differ at [12] of 3 outputs" ${FLUIDSIM} compare ${SCENE} ${OUT}/cpu ${OUT}/other_physics)
run_checked(0 "" ${FLUIDSIM} run ${SCENE} --backend cpu --steps 150 --out ${OUT}/longer)
run_checked(4 "cannot compare: .* has 3 outputs, .* 4" ${FLUIDSIM} compare ${SCENE} ${OUT}/cpu ${OUT}/longer)
file(REMOVE_RECURSE ${OUT}/renamed)
file(COPY ${OUT}/cpu/ DESTINATION ${OUT}/renamed)
file(READ ${OUT}/renamed/summary.json summary)
string(REGEX REPLACE "\"scene\": \"[^\"]*\"" "\"scene\": \"another_scene\"" summary "${summary}")
file(WRITE ${OUT}/renamed/summary.json "${summary}")
run_checked(4 "cannot compare: .*renamed is a run of scene 'another_scene'" ${FLUIDSIM} compare ${SCENE} ${OUT}/cpu ${OUT}/renamed)
