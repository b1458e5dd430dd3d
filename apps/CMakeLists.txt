# The backends a program can pick by name, shared by every app and the tests.
add_library(fluid_backends STATIC common/backends.cpp common/runner.cpp)
target_include_directories(fluid_backends PUBLIC common)
target_link_libraries(fluid_backends PUBLIC fluid_core)
if(FLUID_BUILD_VULKAN)
  target_link_libraries(fluid_backends PUBLIC fluid_vulkan)
  target_compile_definitions(fluid_backends PUBLIC FLUID_HAVE_VULKAN=1)
endif()
fluid_warnings(fluid_backends)

add_executable(fluidsim fluidsim/main.cpp fluidsim/run.cpp)
target_link_libraries(fluidsim PRIVATE fluid_backends CLI11::CLI11)
fluid_warnings(fluidsim)

add_executable(fluidbench fluidbench/main.cpp)
target_link_libraries(fluidbench PRIVATE fluid_backends CLI11::CLI11 nlohmann_json::nlohmann_json)
fluid_warnings(fluidbench)
