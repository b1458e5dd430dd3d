# core: scenes, the pass plan and the double-precision CPU reference. No graphics-API types.
add_library(fluid_core STATIC
  src/scene.cpp
  src/plan.cpp
  src/state.cpp
  src/cpu_backend.cpp
  src/collision.cpp
  src/emitters.cpp
  src/compare.cpp
  src/outputs.cpp
  src/terrain.cpp
  src/surface.cpp)
target_include_directories(fluid_core PUBLIC include)
target_link_libraries(fluid_core PUBLIC glm::glm PRIVATE nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
                      PNG::PNG tinyobjloader::tinyobjloader)
fluid_warnings(fluid_core)
