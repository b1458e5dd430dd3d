// The paper's route to the surface (docs/method.md §3), vertex stage: one point per corner of the
// marked bricks (an indirect draw of SurfaceCounts::draw); the geometry stage does the rest.
// Vulkan runs its GLSL twin, shaders_glsl/surface_points.vert.
#include "surface_stages.hlsli"

SurfacePoint main(uint vertex_id : SV_VertexID) {
  SurfacePoint o;
  o.item = vertex_id;
  o.clip = float4(0.0, 0.0, 0.0, 1.0);
  return o;
}
