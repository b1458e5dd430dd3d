# Measuring runs (fluidsim accuracy and validate): metrics, the accuracy sweep, the physical
# validations and their reports; every run a fluid::Simulation (simulation/).
add_library(fluid_measure STATIC metrics.cpp run_scene.cpp accuracy_sweep.cpp validations.cpp reports.cpp)
target_include_directories(fluid_measure PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fluid_measure PUBLIC fluid_simulation)
fluid_warnings(fluid_measure)
