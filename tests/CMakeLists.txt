find_package(Catch2 REQUIRED)
include(Catch)

# CPU-only tests: scenes, outputs, kernels, the reference.
add_executable(fluid_tests_core test_main.cpp test_scene.cpp test_outputs.cpp test_kernels.cpp test_cpu.cpp
               test_terrain.cpp test_surface.cpp)
target_link_libraries(fluid_tests_core PRIVATE fluid_core Catch2::Catch2 nlohmann_json::nlohmann_json PNG::PNG)
target_compile_definitions(fluid_tests_core PRIVATE FLUID_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
fluid_warnings(fluid_tests_core)
catch_discover_tests(fluid_tests_core TEST_PREFIX "core: ")

if(FLUID_BUILD_VULKAN)
  # Tests that run both backends; the Khronos validation layer is on in every Vulkan backend here.
  add_executable(fluid_tests_vulkan test_main.cpp test_grid.cpp test_vulkan.cpp test_physics.cpp test_runner.cpp
                 test_collision.cpp test_scenes.cpp test_height_render.cpp test_surface_gpu.cpp)
  target_link_libraries(fluid_tests_vulkan PRIVATE fluid_core fluid_vulkan fluid_backends Catch2::Catch2)
  target_compile_definitions(fluid_tests_vulkan PRIVATE FLUID_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  fluid_warnings(fluid_tests_vulkan)
  catch_discover_tests(fluid_tests_vulkan TEST_PREFIX "vulkan: ")
endif()

# The apps end to end: the default command and the error paths, each checked for its exit code
# and its message.
set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.sh)
add_test(NAME "app: fluidsim runs a short dam break on the CPU"
         COMMAND ${EXPECT} 0 "dam_break: cpu .* 5 steps" $<TARGET_FILE:fluidsim> run
                 ${CMAKE_SOURCE_DIR}/scenes/dam_break.json --backend cpu --steps 5 --out ${CMAKE_BINARY_DIR}/test-out/cpu)
add_test(NAME "app: fluidsim rejects a missing scene file"
         COMMAND ${EXPECT} 1 "invalid scene: .*no_such_scene.json" $<TARGET_FILE:fluidsim> run
                 ${CMAKE_SOURCE_DIR}/scenes/no_such_scene.json --backend cpu)
add_test(NAME "app: fluidsim rejects a malformed scene"
         COMMAND ${EXPECT} 1 "invalid scene: .*fluid.spacing" $<TARGET_FILE:fluidsim> run
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_spacing.json --backend cpu)
add_test(NAME "app: fluidsim stops a blow-up with a message and keeps its outputs"
         COMMAND ${EXPECT} 4 "blew up at step" $<TARGET_FILE:fluidsim> run
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/blow_up.json --backend cpu --out ${CMAKE_BINARY_DIR}/test-out/blowup)
add_test(NAME "app: fluidsim rejects an unknown backend"
         COMMAND ${EXPECT} 105 "backend" $<TARGET_FILE:fluidsim> run ${CMAKE_SOURCE_DIR}/scenes/dam_break.json
                 --backend d3d12)
if(FLUID_BUILD_VULKAN)
  # No Vulkan driver at all (the loader finds no ICD): a clear error, not a crash.
  add_test(NAME "app: fluidsim without a Vulkan device says what to do"
           COMMAND ${EXPECT} 3 "--backend cpu.*mesa-vulkan-drivers" $<TARGET_FILE:fluidsim> run
                   ${CMAKE_SOURCE_DIR}/scenes/dam_break.json --backend vulkan --steps 1
                   --out ${CMAKE_BINARY_DIR}/test-out/novk)
  set_tests_properties("app: fluidsim without a Vulkan device says what to do" PROPERTIES
                       ENVIRONMENT "VK_ICD_FILENAMES=/nonexistent/icd.json;VK_DRIVER_FILES=/nonexistent/icd.json")
  add_test(NAME "app: fluidsim runs a short dam break on Vulkan with validation"
           COMMAND ${EXPECT} 0 "dam_break: vulkan .* 5 steps" $<TARGET_FILE:fluidsim> run
                   ${CMAKE_SOURCE_DIR}/scenes/dam_break.json --backend vulkan --steps 5 --validation
                   --out ${CMAKE_BINARY_DIR}/test-out/vulkan)
  set_tests_properties("app: fluidsim runs a short dam break on Vulkan with validation" PROPERTIES
                       FAIL_REGULAR_EXPRESSION "\\[validation")
endif()
# What the plan holds: the terrain pass and its variants only where the scene has a terrain.
add_test(NAME "app: fluidsim plan lists the terrain pass for road_spill"
         COMMAND ${EXPECT} 0 "terrain_collision.*heights:r" $<TARGET_FILE:fluidsim> plan
                 ${CMAKE_SOURCE_DIR}/scenes/road_spill.json)
add_test(NAME "app: fluidsim plan leaves the terrain out of the dam break"
         COMMAND ${EXPECT} 0 "total device memory" $<TARGET_FILE:fluidsim> plan ${CMAKE_SOURCE_DIR}/scenes/dam_break.json)
set_tests_properties("app: fluidsim plan leaves the terrain out of the dam break" PROPERTIES
                     FAIL_REGULAR_EXPRESSION "terrain|heights")
