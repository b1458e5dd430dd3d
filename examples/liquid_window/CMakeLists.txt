# liquid_window: a GLFW window, a Vulkan device of the program's own, the simulation made on that
# device, and the liquid drawn from the simulation's buffers in the program's own render pass.
set(_spirv_headers)
foreach(_stage surface.vert particles.vert shade.frag)
  string(REPLACE "." "_" _name ${_stage})
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/spirv/${_name}.h)
  add_custom_command(OUTPUT ${_out}
                     COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/spirv
                     COMMAND ${GLSLANG_VALIDATOR} -V --quiet --vn ${_name} -o ${_out}
                             ${CMAKE_CURRENT_SOURCE_DIR}/shaders/${_stage}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/${_stage}
                     COMMENT "SPIR-V: ${_stage}" VERBATIM)
  list(APPEND _spirv_headers ${_out})
endforeach()
add_executable(liquid_window main.cpp ${_spirv_headers})
target_include_directories(liquid_window PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/spirv)
target_link_libraries(liquid_window PRIVATE fluid::fluid fluid::vulkan fluid::render_vulkan Vulkan::Vulkan glfw)
if(NOT MSVC)
  target_compile_options(liquid_window PRIVATE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
endif()
