// fuzz_inputs.h - what each fuzz target does with one input (docs/tests.md, "Fuzzing"): the libFuzzer
// entry points (fuzz_*.cpp, scripts/fuzz.sh) and the replay of past findings in the core tests
// (tests/core/test_fuzz_replay.cpp) call the same functions.
//
// Each reads the bytes as the project reads a user's file and returns normally when the reader
// accepts them or refuses them with its documented error (SceneError, CheckpointError,
// std::runtime_error for a PNG); anything else, an exception of another type (std::bad_alloc,
// nlohmann's, std::length_error) or a sanitizer's report, is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace fluid::fuzz {

// A scene's JSON text: parse_scene, then validate_scene on what it accepts.
void scene(const std::uint8_t* data, std::size_t size);
// A checkpoint: the bytes as a file when the first byte is even; else the rest as the payload
// behind a valid header (magic, version, size, checksum), so that the fuzzer reaches the fields
// past the checksum. read_checkpoint, then check_checkpoint against a small scene's plan.
void checkpoint(const std::uint8_t* data, std::size_t size);
// A PNG file: read_png, then as a scene's height map (build_height_field).
void png(const std::uint8_t* data, std::size_t size);
// A Wavefront OBJ file: load_obj, then as a scene's mesh terrain (build_height_field, which
// rasterises it at 32 x 32).
void obj(const std::uint8_t* data, std::size_t size);

// The checkpoint target's scene (JSON): a small column on a slope with an emitter.
extern const char* const kCheckpointScene;

// A scratch file of this process for the readers that take a path (one per target and process).
std::string scratch_path(const char* target);

}  // namespace fluid::fuzz
