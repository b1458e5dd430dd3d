// The paper's route to the surface (docs/method.md §3), geometry stage: marching cubes of the cube
// whose lowest corner is the incoming point, from the field of the compute passes, emitting up
// to five separate triangles with their vertices' positions and normals (not welded). Captured
// by stream output (Direct3D 11) in the order of the points, so triangle i here is triangle i
// of surface_generate.hlsl. Vulkan runs its GLSL twin, shaders_glsl/surface_geometry.geom, since
// plain SM5 HLSL cannot say what transform feedback captures (see README.md).
#include "common.hlsli"
Buffer<uint> brick_slot : FLUID_SRV(FLUID_SLOT_BRICK_SLOT);
Buffer<float> field : FLUID_SRV(FLUID_SLOT_FIELD);
#define FLUID_SURFACE_LOOKUP
#include "surface.hlsli"
#include "surface_stages.hlsli"
StructuredBuffer<int> tri_table : FLUID_SRV(FLUID_SLOT_MC_TABLES);  // McTables::tri_table
StructuredBuffer<uint> marked_bricks : FLUID_SRV(FLUID_SLOT_ACTIVE);

[maxvertexcount(15)]
void main(point SurfacePoint input[1], inout TriangleStream<SurfaceGsOut> stream) {
  uint item = input[0].item;
  uint slot = item / kGroupBrick, l = item % kGroupBrick;
  uint3 c = brick_coord(marked_bricks[slot]) * kBrick + local_coord(l);
  if (!corner_inside(int3(c)) || !cube_inside(c)) return;
  uint cube = cube_case(c);
  for (uint n = 0u; n < 15u && tri_table[16u * cube + n] >= 0; n += 3u) {
    for (uint k = 0u; k < 3u; ++k) {
      uint e = uint(tri_table[16u * cube + n + k]);
      SurfaceVertex v = edge_vertex_data(c + edge_offset(e), edge_axis(e));
      SurfaceGsOut o;
      o.position = v.position;
      o.normal = v.normal;
      o.clip = float4(v.position.xyz, 1.0);
      stream.Append(o);
    }
    stream.RestartStrip();
  }
}
