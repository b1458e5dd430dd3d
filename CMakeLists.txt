cmake_minimum_required(VERSION 3.25)
project(fluid VERSION 0.15.0 LANGUAGES C CXX
        DESCRIPTION "Real-time SPH fluid with height-map collision (GraphiCon 2012 method)")

include(GNUInstallDirs)  # CMAKE_INSTALL_INCLUDEDIR and friends, for the targets' install interface
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Warnings as errors in CI builds (CI=true in the environment) or on request.
if(DEFINED ENV{CI} AND "$ENV{CI}" STREQUAL "true")
  set(_werror_default ON)
else()
  set(_werror_default OFF)
endif()
option(FLUID_WERROR "Treat warnings as errors" ${_werror_default})
option(FLUID_BUILD_TESTS "Build the Catch2 tests" ON)
option(FLUID_BUILD_VULKAN "Build the Vulkan backend" ON)
option(FLUID_BUILD_D3D11 "Build the Direct3D 11 backend (Windows, or a mingw-w64 cross build)" ${WIN32})
# PNG files (libpng): PNG terrains and --render pictures. Off in the mingw cross build, which has
# no libpng; those features then fail with a clear error.
option(FLUID_WITH_PNG "PNG support through libpng" ON)
# AddressSanitizer and UndefinedBehaviorSanitizer on every target (scripts/sanitize.sh): any
# finding stops the program.
option(FLUID_FUZZ "Build the libFuzzer targets (tests/fuzz; clang, with ASan and UBSan): scripts/fuzz.sh" OFF)
if(FLUID_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FLUID_FUZZ needs clang (libFuzzer): configure with CXX=clang++ CC=clang (scripts/fuzz.sh)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
option(FLUID_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(FLUID_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
  # GCC 12's -Wmaybe-uninitialized misfires on libstdc++'s <regex> (std::function inside
  # _State) in instrumented code; the build without sanitizers keeps the warning.
  add_compile_options($<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
endif()

function(fluid_warnings target)
  if(MSVC)
    target_compile_options(${target} PRIVATE /W4 $<$<BOOL:${FLUID_WERROR}>:/WX>)
  else()
    # -Wrestrict: GCC 12 false positives inside std::string at -O3 (GCC PR 105651).
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                           $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>
                           $<$<BOOL:${FLUID_WERROR}>:-Werror>)
  endif()
endfunction()

if(FLUID_HOST_HEADERS)
  include(cmake/FluidHostHeaders.cmake)  # cross builds: the build machine's header-only libraries
else()
  find_package(glm REQUIRED)
  find_package(nlohmann_json 3.10 REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(tinyobjloader REQUIRED)
endif()
# The CPU reference's loops use OpenMP 3.1 (max reductions), beyond MSVC's /openmp (2.0): the
# Windows preset turns it off and the reference runs on one thread there.
option(FLUID_WITH_OPENMP "Run the CPU reference's loops in parallel (OpenMP 3.1)" ON)
if(FLUID_WITH_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
else()
  add_library(OpenMP::OpenMP_CXX INTERFACE IMPORTED)  # nothing to link; the pragmas are ignored
endif()
find_package(Threads REQUIRED)
if(FLUID_WITH_PNG)
  find_package(PNG REQUIRED)
endif()

include(cmake/FluidResources.cmake)  # fluid/slots.h from the resource table
# The table of every shader's bindings (fluid/shader_bindings.h) is made at build time from the
# compiled shaders by a build tool (tools/); a cross build, whose tools would not run here, takes
# the one a build for this machine made: -DFLUID_SHADER_BINDINGS_SOURCE=<build>/generated/shader_bindings.cpp.
set(FLUID_SHADER_BINDINGS_SOURCE "" CACHE FILEPATH "A shader_bindings.cpp made by a native build (cross builds)")
if(FLUID_SHADER_BINDINGS_SOURCE)
  set(FLUID_SHADER_BINDINGS_GIVEN ON)
  if(NOT EXISTS ${FLUID_SHADER_BINDINGS_SOURCE})
    message(FATAL_ERROR "FLUID_SHADER_BINDINGS_SOURCE: ${FLUID_SHADER_BINDINGS_SOURCE} does not exist (build the "
                        "target fluid_shader_bindings_table in a native build first)")
  endif()
else()
  set(FLUID_SHADER_BINDINGS_GIVEN OFF)
  set(FLUID_SHADER_BINDINGS_SOURCE ${PROJECT_BINARY_DIR}/generated/shader_bindings.cpp)
endif()
add_subdirectory(core)
if(NOT FLUID_SHADER_BINDINGS_GIVEN)
  add_subdirectory(tools)
  add_subdirectory(shaders_hlsl)
  add_dependencies(fluid_core fluid_shader_bindings_table)
endif()
if(FLUID_BUILD_VULKAN)
  add_subdirectory(shaders_glsl)
  add_subdirectory(backend_vulkan)
  add_subdirectory(render_vulkan)
endif()
if(FLUID_BUILD_D3D11)
  add_subdirectory(backend_d3d11)
endif()
add_subdirectory(simulation)
add_subdirectory(measure)  # fluid_measure: the measuring runs of fluidsim and the tests
add_subdirectory(apps)
if(NOT FLUID_HOST_HEADERS)
  include(cmake/FluidInstall.cmake)  # the installed package: find_package(fluid)
endif()
if(FLUID_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
