// layout.h - packing the double-precision host State into the device buffers of interop.h and
// back. Shared by every GPU backend, so that they differ only in how they move the bytes.
#pragma once

#include "fluid/plan.h"
#include "fluid/state.h"
#include "fluid/surface.h"

#include <cstddef>
#include <vector>

namespace fluid {

// The bytes of one buffer of the plan for a state (zeros where the state's array is empty).
std::vector<std::byte> pack_buffer(const Plan& plan, const State& state, ResourceId id);
// Overwrite the state's array for one buffer from the device bytes.
void unpack_buffer(const Plan& plan, ResourceId id, const std::vector<std::byte>& bytes, State& state);

// The host's scalars of the device's StepState.
StepScalars step_scalars(const gpu::StepState& st);

// set_state's check, for every GPU backend: std::invalid_argument when the state holds more
// particles than the plan's capacity, or more live ones than it holds.
void check_state_fits(const Plan& plan, const State& state);
// emit()'s upload, for every GPU backend: the Particle records of `fresh`, to be written at slot
// n_active; std::length_error when they do not fit the capacity beside the n_active live ones.
std::vector<std::byte> pack_emitted(const Plan& plan, const std::vector<Particle>& fresh, std::uint32_t n_active);

// The surface passes' mesh from the bytes of their vertex buffer (SurfaceVertex records) and
// index buffer (3 per triangle), each holding exactly the counts' worth; flat normals filled.
SurfaceMesh unpack_surface(const std::vector<std::byte>& vertices, const std::vector<std::byte>& indices);
// The geometry-shader route's captured triangles: 3 SurfaceVertex records a triangle, not welded.
SurfaceMesh unpack_surface_soup(const std::vector<std::byte>& vertices);

}  // namespace fluid
