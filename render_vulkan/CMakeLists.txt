# render_vulkan: pictures of a scene on the Vulkan graphics pipeline - the scene renderer
# (scene_render.h offscreen, scene_draw.h into a caller's render pass: the viewer's swapchain),
# the height-map bake (height_render.h) and the camera (camera.h) - with its GLSL (shaders/).
# It runs on a VulkanContext (backend_vulkan) through the helpers of vulkan_helpers.h.
include(${PROJECT_SOURCE_DIR}/cmake/FluidShaders.cmake)
add_subdirectory(shaders)

add_library(fluid_render_vulkan STATIC src/scene_render.cpp src/scene_draw.cpp src/height_render.cpp src/camera.cpp)
target_include_directories(fluid_render_vulkan PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fluid_render_vulkan PUBLIC fluid_vulkan PRIVATE fluid_volk fluid_shaders_render)
fluid_warnings(fluid_render_vulkan)
# `VkFooCreateInfo info{VK_STRUCTURE_TYPE_...}` zero-initialises the rest on purpose.
if(NOT MSVC)
  target_compile_options(fluid_render_vulkan PRIVATE -Wno-missing-field-initializers)
endif()
