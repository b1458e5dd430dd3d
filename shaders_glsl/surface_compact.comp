#version 450
#extension GL_GOOGLE_include_directive : require
// Surface, step 4: the marked bricks, listed by slot (the exclusive prefix sum of the marks),
// and the arguments of the indirect dispatches and draw; the totals are reset for the
// generation pass to write.
#include "common.glsl"
#include "surface.glsl"
layout(local_size_x = FLUID_GROUP_CELLS) in;
layout(std430, binding = FLUID_SLOT_BRICK_FLAGS) readonly buffer BrickFlags { uvec2 brick_flags[]; };
layout(std430, binding = FLUID_SLOT_SCAN_OUT) readonly buffer SlotScan { uvec2 slot_scan[]; };
layout(std430, binding = FLUID_SLOT_BRICK_SLOT) writeonly buffer BrickSlot { uint brick_slot[]; };
layout(std430, binding = FLUID_SLOT_ACTIVE) writeonly buffer Active { uint marked_bricks[]; };
layout(std430, binding = FLUID_SLOT_SURF_COUNTS) writeonly buffer Counts { SurfaceCounts counts; };

void main() {
  uint b = gl_GlobalInvocationID.x;
  if (b >= S.brick_dims.w) return;
  bool marked = brick_flags[b].x != 0u;
  uint slot = slot_scan[b].x;
  brick_slot[b] = marked ? slot : FLUID_NO_SLOT;
  if (marked) marked_bricks[slot] = b;
  if (b == S.brick_dims.w - 1u) {
    uint n = slot + (marked ? 1u : 0u);
    counts.dispatch = uvec4(n, 1u, 1u, n);
    counts.draw = uvec4(n * FLUID_GROUP_BRICK, 1u, 0u, 0u);
    counts.n_vertices = 0u;
    counts.n_triangles = 0u;
  }
}
