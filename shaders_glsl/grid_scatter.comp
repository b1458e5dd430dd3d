#version 450
#extension GL_GOOGLE_include_directive : require
// Counting sort, step 3: write each particle to its slot in cell order.
#include "common.glsl"
layout(local_size_x = FLUID_GROUP_PARTICLES) in;
layout(std430, binding = FLUID_SLOT_PARTICLES) readonly buffer Particles { Particle particles[]; };
layout(std430, binding = FLUID_SLOT_CELL_OF) readonly buffer CellOf { uint cell_of[]; };
layout(std430, binding = FLUID_SLOT_RANK) readonly buffer Rank { uint rank[]; };
layout(std430, binding = FLUID_SLOT_CELL_START) readonly buffer CellStart { uint cell_start[]; };
layout(std430, binding = FLUID_SLOT_SORTED) writeonly buffer Sorted { Particle sorted[]; };
layout(std430, binding = FLUID_SLOT_STEP) readonly buffer Step { StepState step; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= step.n_active) return;
  sorted[cell_start[cell_of[i]] + rank[i]] = particles[i];
}
