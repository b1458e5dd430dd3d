# core: scenes, the pass plan and the double-precision CPU reference. No graphics-API types.
add_library(fluid_core STATIC
  src/scene_read.cpp
  src/scene_validate.cpp
  src/boundary.cpp
  src/plan.cpp
  src/policy.cpp
  src/state.cpp
  src/cpu_backend.cpp
  src/gpu_backend.cpp
  src/collision.cpp
  src/emitters.cpp
  src/compare.cpp
  src/outputs.cpp
  src/terrain.cpp
  src/surface.cpp
  src/image.cpp
  src/atomic_file.cpp
  src/checkpoint.cpp
  src/vtk.cpp)
target_include_directories(fluid_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fluid_core PUBLIC glm::glm PRIVATE nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
                      tinyobjloader::tinyobjloader)
if(FLUID_WITH_PNG)
  target_link_libraries(fluid_core PRIVATE PNG::PNG)
  target_compile_definitions(fluid_core PRIVATE FLUID_WITH_PNG=1)
endif()
fluid_warnings(fluid_core)
