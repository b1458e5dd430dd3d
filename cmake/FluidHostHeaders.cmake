# Cross builds (cmake/mingw-w64.cmake sets FLUID_HOST_HEADERS): the header-only libraries the
# project uses, taken from the build machine's include folder through a staging folder of
# symbolic links to exactly those, so that no other host header can be picked up by accident.
# Defines the targets that find_package would: glm::glm, nlohmann_json::nlohmann_json,
# CLI11::CLI11, Catch2::Catch2 (v2, single header) and tinyobjloader::tinyobjloader (its
# implementation compiled here for the target).
set(_stage ${CMAKE_BINARY_DIR}/host-headers)
file(MAKE_DIRECTORY ${_stage})
foreach(_entry glm nlohmann CLI catch2 tiny_obj_loader.h)
  if(NOT EXISTS ${FLUID_HOST_HEADERS}/${_entry})
    message(FATAL_ERROR "cross build: ${FLUID_HOST_HEADERS}/${_entry} is missing (Debian packages libglm-dev "
                        "nlohmann-json3-dev libcli11-dev catch2 libtinyobjloader-dev)")
  endif()
  if(NOT EXISTS ${_stage}/${_entry})
    file(CREATE_LINK ${FLUID_HOST_HEADERS}/${_entry} ${_stage}/${_entry} SYMBOLIC)
  endif()
endforeach()

foreach(_target glm::glm nlohmann_json::nlohmann_json CLI11::CLI11 Catch2::Catch2)
  add_library(${_target} INTERFACE IMPORTED)
  set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${_stage}
                                              INTERFACE_SYSTEM_INCLUDE_DIRECTORIES ${_stage})
endforeach()

set(_tinyobj ${CMAKE_BINARY_DIR}/host-headers-src/tinyobjloader.cpp)
file(CONFIGURE OUTPUT ${_tinyobj} CONTENT "#define TINYOBJLOADER_IMPLEMENTATION\n#include <tiny_obj_loader.h>\n")
add_library(fluid_tinyobjloader STATIC ${_tinyobj})
target_include_directories(fluid_tinyobjloader SYSTEM PUBLIC ${_stage})
add_library(tinyobjloader::tinyobjloader ALIAS fluid_tinyobjloader)
