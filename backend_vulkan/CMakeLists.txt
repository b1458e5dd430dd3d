# backend_vulkan: lowers the core's Plan to Vulkan compute, through volk (no link-time loader), and
# the small Vulkan layer the renderer, the viewer and a host share (include/fluid/vulkan_helpers.h).
find_package(Vulkan REQUIRED)  # headers only; volk loads libvulkan at run time
find_path(VOLK_INCLUDE_DIR volk.h REQUIRED)

# volk's symbols renamed for this library (include/fluid/vulkan_volk.h), so that a host program can
# link the system loader or a volk of its own beside it.
include(${PROJECT_SOURCE_DIR}/cmake/FluidVolkNames.cmake)
fluid_volk_names(${VOLK_INCLUDE_DIR}/volk.h ${CMAKE_CURRENT_BINARY_DIR}/generated/fluid_volk_names.h)
add_library(fluid_volk STATIC src/volk_impl.c)
target_include_directories(fluid_volk PUBLIC $<BUILD_INTERFACE:${VOLK_INCLUDE_DIR}>
                           $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
                           $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_definitions(fluid_volk PUBLIC VK_NO_PROTOTYPES)
target_link_libraries(fluid_volk PUBLIC Vulkan::Headers ${CMAKE_DL_LIBS})

add_library(fluid_vulkan STATIC src/vulkan_backend.cpp src/vulkan_context.cpp src/vk_check.cpp src/vk_instance.cpp
            src/vulkan_helpers.cpp)
target_sources(fluid_vulkan PRIVATE src/vulkan_resources.cpp src/vulkan_pipelines.cpp src/vulkan_geometry.cpp)
target_include_directories(fluid_vulkan PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fluid_vulkan PUBLIC fluid_core Vulkan::Headers PRIVATE fluid_volk fluid_shaders_glsl fluid_shaders_hlsl)
fluid_warnings(fluid_vulkan)
# `VkFooCreateInfo info{VK_STRUCTURE_TYPE_...}` zero-initialises the rest on purpose.
if(NOT MSVC)
  target_compile_options(fluid_vulkan PRIVATE -Wno-missing-field-initializers)
endif()

# For the tests that look inside the backend (test_extremes reads the device's limits as the
# backend does): the internal headers (vk_instance.h, vk_check.h) and volk.
add_library(fluid_vulkan_internal INTERFACE)
target_include_directories(fluid_vulkan_internal INTERFACE src)
target_link_libraries(fluid_vulkan_internal INTERFACE fluid_vulkan fluid_volk)
