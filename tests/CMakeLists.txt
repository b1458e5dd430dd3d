find_package(Catch2 REQUIRED)
include(Catch)

# CPU-only tests: scenes, outputs, kernels, the reference.
add_executable(fluid_tests_core test_main.cpp test_scene.cpp test_outputs.cpp test_kernels.cpp test_cpu.cpp)
target_link_libraries(fluid_tests_core PRIVATE fluid_core Catch2::Catch2 nlohmann_json::nlohmann_json)
target_compile_definitions(fluid_tests_core PRIVATE FLUID_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
fluid_warnings(fluid_tests_core)
catch_discover_tests(fluid_tests_core TEST_PREFIX "core: ")

if(FLUID_BUILD_VULKAN)
  # Tests that run both backends; the Khronos validation layer is on in every Vulkan backend here.
  add_executable(fluid_tests_vulkan test_main.cpp test_grid.cpp test_vulkan.cpp test_physics.cpp)
  target_link_libraries(fluid_tests_vulkan PRIVATE fluid_core fluid_vulkan Catch2::Catch2)
  fluid_warnings(fluid_tests_vulkan)
  catch_discover_tests(fluid_tests_vulkan TEST_PREFIX "vulkan: ")
endif()

# The apps end to end: the default command and the error paths.
add_test(NAME "app: fluidsim runs a short dam break on the CPU"
         COMMAND fluidsim run ${CMAKE_SOURCE_DIR}/scenes/dam_break.json --backend cpu --steps 5
                 --out ${CMAKE_BINARY_DIR}/test-out/cpu)
add_test(NAME "app: fluidsim rejects a missing scene file"
         COMMAND fluidsim run ${CMAKE_SOURCE_DIR}/scenes/no_such_scene.json --backend cpu)
set_tests_properties("app: fluidsim rejects a missing scene file" PROPERTIES
                     PASS_REGULAR_EXPRESSION "invalid scene: .*no_such_scene.json")
add_test(NAME "app: fluidsim rejects a malformed scene"
         COMMAND fluidsim run ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_spacing.json --backend cpu)
set_tests_properties("app: fluidsim rejects a malformed scene" PROPERTIES
                     PASS_REGULAR_EXPRESSION "invalid scene: .*fluid.spacing")
if(FLUID_BUILD_VULKAN)
  # No Vulkan driver at all (the loader finds no ICD): a clear error, not a crash.
  add_test(NAME "app: fluidsim without a Vulkan device says what to do"
           COMMAND fluidsim run ${CMAKE_SOURCE_DIR}/scenes/dam_break.json --backend vulkan --steps 1
                   --out ${CMAKE_BINARY_DIR}/test-out/novk)
  set_tests_properties("app: fluidsim without a Vulkan device says what to do" PROPERTIES
                       ENVIRONMENT "VK_ICD_FILENAMES=/nonexistent/icd.json;VK_DRIVER_FILES=/nonexistent/icd.json"
                       PASS_REGULAR_EXPRESSION "--backend cpu.*mesa-vulkan-drivers")
  add_test(NAME "app: fluidsim runs a short dam break on Vulkan with validation"
           COMMAND fluidsim run ${CMAKE_SOURCE_DIR}/scenes/dam_break.json --backend vulkan --steps 5 --validation
                   --out ${CMAKE_BINARY_DIR}/test-out/vulkan)
  set_tests_properties("app: fluidsim runs a short dam break on Vulkan with validation" PROPERTIES
                       FAIL_REGULAR_EXPRESSION "\\[validation")
endif()
