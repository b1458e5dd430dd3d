# fluid_simulation: one simulation of a scene (include/fluid/simulation.h) as every app runs it -
# the terrain baked, the plan built, a backend picked by name (backends.h) holding the initial
# state - and the whole run with its outputs (runner.h).
add_library(fluid_simulation STATIC src/simulation.cpp src/backends.cpp src/runner.cpp src/clock.cpp)
# (include/fluid as well: older sources still say #include "backends.h" / "runner.h")
target_include_directories(fluid_simulation PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                   $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include/fluid>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fluid_simulation PUBLIC fluid_core)
if(FLUID_BUILD_VULKAN)
  target_link_libraries(fluid_simulation PUBLIC fluid_vulkan fluid_render_vulkan)
  target_compile_definitions(fluid_simulation PUBLIC FLUID_HAVE_VULKAN=1)
endif()
if(FLUID_BUILD_D3D11)
  target_link_libraries(fluid_simulation PUBLIC fluid_d3d11)
  target_compile_definitions(fluid_simulation PUBLIC FLUID_HAVE_D3D11=1)
endif()
fluid_warnings(fluid_simulation)
