# The examples: programs that use the simulator as a library, the way an engine would, built
# against the *installed* package (cmake --install), never against the source tree:
#   cmake --install build --prefix /opt/fluid
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=/opt/fluid && cmake --build build-examples
# The tests do exactly this (tests/apps/example_package.cmake).
cmake_minimum_required(VERSION 3.25)
project(fluid_examples LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(fluid 0.15 CONFIG REQUIRED)
if(NOT fluid_VULKAN_FOUND)
  message(FATAL_ERROR "the installed fluid package has no Vulkan backend (fluid::vulkan)")
endif()
find_package(Vulkan REQUIRED)  # the host's own loader: the example calls Vulkan directly
find_package(glfw3 3.3 REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

add_subdirectory(liquid_window)
