add_executable(fluidsim fluidsim/main.cpp fluidsim/run.cpp fluidsim/stability.cpp fluidsim/accuracy.cpp fluidsim/compare.cpp fluidsim/surface.cpp)
target_link_libraries(fluidsim PRIVATE fluid_measure CLI11::CLI11 nlohmann_json::nlohmann_json)
fluid_warnings(fluidsim)

add_executable(fluidbench fluidbench/main.cpp)
target_link_libraries(fluidbench PRIVATE fluid_simulation CLI11::CLI11 nlohmann_json::nlohmann_json)
fluid_warnings(fluidbench)

# The viewer: a GLFW window with a Vulkan swapchain, drawing with the scene renderer.
if(FLUID_BUILD_VULKAN)
  find_package(glfw3 3.3 QUIET)
  find_path(STB_INCLUDE_DIR stb_easy_font.h PATH_SUFFIXES stb)  # Debian: include/stb/, vcpkg: include/
  if(glfw3_FOUND AND STB_INCLUDE_DIR)
    add_executable(fluidview fluidview/main.cpp fluidview/swapchain.cpp fluidview/input.cpp fluidview/overlay.cpp)
    target_include_directories(fluidview SYSTEM PRIVATE ${STB_INCLUDE_DIR})
    target_link_libraries(fluidview PRIVATE fluid_simulation fluid_render_vulkan fluid_volk glfw CLI11::CLI11)
    fluid_warnings(fluidview)
    if(NOT MSVC)
      target_compile_options(fluidview PRIVATE -Wno-missing-field-initializers)
    endif()
  else()
    message(STATUS "fluidview left out: needs GLFW 3.3 (libglfw3-dev) and stb (libstb-dev)")
  endif()
endif()
