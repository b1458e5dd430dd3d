# Build tools: the SPIR-V reader and the generator of the shaders' bindings table.
add_library(fluid_spirv STATIC spirv/spirv_module.cpp)
target_include_directories(fluid_spirv PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/spirv)
target_link_libraries(fluid_spirv PUBLIC fluid_resources)
fluid_warnings(fluid_spirv)

add_executable(fluid_shader_bindings shader_bindings/main.cpp)
target_link_libraries(fluid_shader_bindings PRIVATE fluid_spirv)
fluid_warnings(fluid_shader_bindings)
