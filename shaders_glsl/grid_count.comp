#version 450
#extension GL_GOOGLE_include_directive : require
// Counting sort, step 1: the cell of each particle, and its rank within the cell from an atomic
// counter (any order within a cell is valid).
#include "common.glsl"
layout(local_size_x = FLUID_GROUP_PARTICLES) in;
layout(std430, binding = FLUID_SLOT_PARTICLES) readonly buffer Particles { Particle particles[]; };
layout(std430, binding = FLUID_SLOT_CELL_OF) writeonly buffer CellOf { uint cell_of[]; };
layout(std430, binding = FLUID_SLOT_RANK) writeonly buffer Rank { uint rank[]; };
layout(std430, binding = FLUID_SLOT_CELL_COUNT) buffer CellCount { uint cell_count[]; };
layout(std430, binding = FLUID_SLOT_STEP) readonly buffer Step { StepState step; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= step.n_active) return;
  uint c = cell_linear(cell_coord(particles[i].position));
  cell_of[i] = c;
  rank[i] = atomicAdd(cell_count[c], 1u);
}
