#version 450
#extension GL_GOOGLE_include_directive : require
// The paper's route to the surface (docs/method.md §3), geometry stage: marching cubes of the cube
// whose lowest corner is the incoming point, from the field of the compute passes, emitting up
// to five separate triangles with their vertices' positions and normals (not welded). Captured
// by transform feedback in the order of the points, so triangle i here is triangle i of
// surface_generate (shaders_hlsl/surface_generate.hlsl). Drawn (VulkanBackend::draw_surface_geometry_shader), the same triangles
// are rasterised through view_proj and shaded by surface_shade.frag; captured, view_proj is the
// identity and nothing is rasterised.
#include "common.glsl"
layout(binding = FLUID_SLOT_BRICK_SLOT) uniform usamplerBuffer brick_slot;  // typed buffers (plan.h): texel fetches
layout(binding = FLUID_SLOT_FIELD) uniform samplerBuffer field;
#define FLUID_SURFACE_LOOKUP
#include "surface.glsl"
layout(std430, binding = FLUID_SLOT_MC_TABLES) readonly buffer Tables { McTables tables; };
layout(std430, binding = FLUID_SLOT_ACTIVE) readonly buffer Active { uint marked_bricks[]; };

layout(push_constant) uniform Draw { mat4 view_proj; } D;

layout(points) in;
layout(triangle_strip, max_vertices = 15) out;
layout(location = 0) flat in uint v_item[];
// The captured vertex has the layout of SurfaceVertex (interop.h).
layout(location = 0, xfb_buffer = 0, xfb_offset = 0, xfb_stride = 32) out vec4 g_position;
layout(location = 1, xfb_buffer = 0, xfb_offset = 16) out vec4 g_normal;

void main() {
  uint item = v_item[0];
  uint slot = item / FLUID_GROUP_BRICK, l = item % FLUID_GROUP_BRICK;
  uvec3 c = brick_coord(marked_bricks[slot]) * FLUID_BRICK + local_coord(l);
  if (!corner_inside(ivec3(c)) || !cube_inside(c)) return;
  uint cube = cube_case(c);
  for (uint n = 0u; n < 15u && tables.tri_table[16u * cube + n] >= 0; n += 3u) {
    for (uint k = 0u; k < 3u; ++k) {
      uint e = uint(tables.tri_table[16u * cube + n + k]);
      SurfaceVertex v = edge_vertex_data(c + edge_offset(e), edge_axis(e));
      g_position = v.position;
      g_normal = v.normal;
      gl_Position = D.view_proj * vec4(v.position.xyz, 1.0);
      EmitVertex();
    }
    EndPrimitive();
  }
}
