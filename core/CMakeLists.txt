# core: scenes, the pass plan and the double-precision CPU reference. No graphics-API types.
# src/scene: reading and validating scenes, the emitters' schedule; src/plan: the pass plan, the
# method's numbers, the host State and the host side of the GPU backends; src/reference: the CPU
# reference, its surface and the comparison of backends' buffers; src/world: the terrain, the
# boundary samples and the height-map collision; src/io: the files the runs write and read.

# The resource table and the plan's enum names: what the build-time shader reflection
# (tools/shader_bindings) needs of the core.
add_library(fluid_resources STATIC src/plan/resources.cpp)
target_include_directories(fluid_resources PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                  $<BUILD_INTERFACE:${FLUID_GENERATED_INCLUDE}>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fluid_resources PUBLIC glm::glm)
fluid_warnings(fluid_resources)

add_library(fluid_core STATIC
  src/scene/scene_read.cpp
  src/scene/scene_validate.cpp
  src/scene/emitters.cpp
  src/plan/plan.cpp
  src/plan/policy.cpp
  src/plan/state.cpp
  src/plan/gpu_backend.cpp
  src/reference/cpu_backend.cpp
  src/reference/surface.cpp
  src/reference/compare.cpp
  src/world/terrain.cpp
  src/world/boundary.cpp
  src/world/collision.cpp
  src/io/outputs.cpp
  src/io/vtk.cpp
  src/io/checkpoint.cpp
  src/io/atomic_file.cpp
  src/image.cpp)
target_include_directories(fluid_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                             $<BUILD_INTERFACE:${FLUID_GENERATED_INCLUDE}>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Every shader's bindings, generated from the compiled shaders (shaders_hlsl/CMakeLists.txt), or
# in a cross build the build machine's (FLUID_SHADER_BINDINGS_SOURCE).
target_sources(fluid_core PRIVATE ${FLUID_SHADER_BINDINGS_SOURCE})
if(NOT FLUID_SHADER_BINDINGS_GIVEN)  # made by shaders_hlsl/CMakeLists.txt, later in the configure
  set_source_files_properties(${FLUID_SHADER_BINDINGS_SOURCE} PROPERTIES GENERATED TRUE)
endif()
# The core's private headers, by folder: "io/little_endian.h", "reference/mc_tables.h".
target_include_directories(fluid_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(fluid_core PUBLIC glm::glm fluid_resources PRIVATE nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
                      tinyobjloader::tinyobjloader)
if(FLUID_WITH_PNG)
  target_link_libraries(fluid_core PRIVATE PNG::PNG)
  target_compile_definitions(fluid_core PRIVATE FLUID_WITH_PNG=1)
endif()
fluid_warnings(fluid_core)
