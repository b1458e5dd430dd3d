# The installed CMake package (`cmake --install build --prefix P`): the public headers in
# P/include/fluid, the static libraries in P/lib, and P/lib/cmake/fluid/fluidConfig.cmake, so
# that another project does
#   find_package(fluid CONFIG REQUIRED)
#   target_link_libraries(app PRIVATE fluid::fluid)   # and fluid::vulkan / fluid::d3d11 where built
# fluid::fluid is fluid::Simulation (simulation.h) with every backend this build has; fluid::core
# the scenes, plans and CPU reference alone; fluid::render_vulkan the renderer and the camera
# (with fluid::vulkan, whose vulkan_helpers.h a host may use too). examples/ is built against it in the tests. Not in
# the mingw-w64 cross build (its header-only dependencies are the build machine's).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(_fluid_export fluid_core fluid_resources fluid_simulation)
set_target_properties(fluid_core PROPERTIES EXPORT_NAME core)
set_target_properties(fluid_resources PROPERTIES EXPORT_NAME resources_private)
set_target_properties(fluid_simulation PROPERTIES EXPORT_NAME fluid)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/include/fluid ${PROJECT_SOURCE_DIR}/simulation/include/fluid
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${FLUID_GENERATED_INCLUDE}/fluid/slots.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fluid)  # generated from resources.def
if(FLUID_BUILD_VULKAN)
  list(APPEND _fluid_export fluid_vulkan fluid_render_vulkan fluid_volk fluid_shaders_glsl fluid_shaders_hlsl
       fluid_shaders_render)
  set_target_properties(fluid_vulkan PROPERTIES EXPORT_NAME vulkan)
  set_target_properties(fluid_render_vulkan PROPERTIES EXPORT_NAME render_vulkan)
  set_target_properties(fluid_volk PROPERTIES EXPORT_NAME volk_private)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/backend_vulkan/include/fluid ${PROJECT_SOURCE_DIR}/render_vulkan/include/fluid
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  # vulkan_volk.h's renames, beside it.
  install(FILES ${PROJECT_BINARY_DIR}/backend_vulkan/generated/fluid_volk_names.h
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fluid)
endif()
if(FLUID_BUILD_D3D11)
  list(APPEND _fluid_export fluid_d3d11 fluid_hlsl_dxbc)
  set_target_properties(fluid_d3d11 PROPERTIES EXPORT_NAME d3d11)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/backend_d3d11/include/fluid DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()

install(TARGETS ${_fluid_export} EXPORT fluidTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(_fluid_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/fluid)
install(EXPORT fluidTargets NAMESPACE fluid:: DESTINATION ${_fluid_cmake_dir})
set(FLUID_PACKAGE_VULKAN ${FLUID_BUILD_VULKAN})
set(FLUID_PACKAGE_D3D11 ${FLUID_BUILD_D3D11})
set(FLUID_PACKAGE_OPENMP ${FLUID_WITH_OPENMP})
set(FLUID_PACKAGE_PNG ${FLUID_WITH_PNG})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/fluidConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/fluidConfig.cmake INSTALL_DESTINATION ${_fluid_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/fluidConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/fluidConfig.cmake ${PROJECT_BINARY_DIR}/fluidConfigVersion.cmake
        DESTINATION ${_fluid_cmake_dir})
