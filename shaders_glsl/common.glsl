// common.glsl - included by every compute shader: the interop header, the parameter block and
// the grid helpers. Kernels follow METHOD.md §1 in the scaled form documented in interop.h.
#define FLUID_GLSL
#include "fluid/interop.h"

layout(std140, binding = FLUID_SLOT_PARAMS) uniform ParamsBlock { SimParams P; };

// Integer cell coordinates of a position, clamped into the grid.
ivec3 cell_coord(vec3 x) {
  ivec3 c = ivec3(floor((x - P.domain_min.xyz) / P.cell_size));
  return clamp(c, ivec3(0), ivec3(P.grid_dims.xyz) - 1);
}

uint cell_linear(ivec3 c) {
  return uint(c.x) + P.grid_dims.x * (uint(c.y) + P.grid_dims.y * uint(c.z));
}

bool cell_inside(ivec3 c) {
  return all(greaterThanEqual(c, ivec3(0))) && all(lessThan(c, ivec3(P.grid_dims.xyz)));
}
