// fuzz_main.cpp - a libFuzzer entry point: built once per target (tests/fuzz/CMakeLists.txt) with
// FLUID_FUZZ_TARGET the function of fuzz_inputs.h it calls.
#include "fuzz_inputs.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fluid::fuzz::FLUID_FUZZ_TARGET(data, size);
  return 0;
}
