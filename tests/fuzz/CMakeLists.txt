# The fuzz targets' bodies (fuzz_inputs.h): linked into the simulation tests, which replay past
# findings (tests/data/fuzz/), and with FLUID_FUZZ=ON (clang, scripts/fuzz.sh) into one libFuzzer
# executable per target and the seed writer.
add_library(fluid_fuzz_inputs STATIC fuzz_inputs.cpp)
target_include_directories(fluid_fuzz_inputs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fluid_fuzz_inputs PUBLIC fluid_simulation)
fluid_warnings(fluid_fuzz_inputs)
if(FLUID_FUZZ)
  foreach(target scene checkpoint png obj)
    add_executable(fuzz_${target} fuzz_main.cpp)
    target_compile_definitions(fuzz_${target} PRIVATE FLUID_FUZZ_TARGET=${target})
    target_link_libraries(fuzz_${target} PRIVATE fluid_fuzz_inputs)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
  add_executable(fuzz_seeds fuzz_seeds.cpp)
  target_link_libraries(fuzz_seeds PRIVATE fluid_fuzz_inputs)
endif()
