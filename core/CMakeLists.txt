# core: scenes, the pass plan and the double-precision CPU reference. No graphics-API types.

# The resource table and the plan's enum names: what the build-time shader reflection
# (tools/shader_bindings) needs of the core.
add_library(fluid_resources STATIC src/resources.cpp)
target_include_directories(fluid_resources PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                  $<BUILD_INTERFACE:${FLUID_GENERATED_INCLUDE}>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fluid_resources PUBLIC glm::glm)
fluid_warnings(fluid_resources)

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
  src/camera.cpp
  src/image.cpp
  src/atomic_file.cpp
  src/checkpoint.cpp
  src/vtk.cpp)
target_include_directories(fluid_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                             $<BUILD_INTERFACE:${FLUID_GENERATED_INCLUDE}>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Every shader's bindings, generated from the compiled shaders (shaders_hlsl/CMakeLists.txt), or
# in a cross build the build machine's (FLUID_SHADER_BINDINGS_SOURCE).
target_sources(fluid_core PRIVATE ${FLUID_SHADER_BINDINGS_SOURCE})
if(TARGET fluid_shader_bindings_table OR NOT FLUID_SHADER_BINDINGS_GIVEN)
  set_source_files_properties(${FLUID_SHADER_BINDINGS_SOURCE} PROPERTIES GENERATED TRUE)
endif()
target_link_libraries(fluid_core PUBLIC glm::glm fluid_resources PRIVATE nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
                      tinyobjloader::tinyobjloader)
if(FLUID_WITH_PNG)
  target_link_libraries(fluid_core PRIVATE PNG::PNG)
  target_compile_definitions(fluid_core PRIVATE FLUID_WITH_PNG=1)
endif()
fluid_warnings(fluid_core)
