// surface_stages.hlsli - the interface of the geometry-shader route (surface_points.vs.hlsl ->
// surface_geometry.gs.hlsl). The geometry stage's output is what Direct3D 11 stream output
// captures: SURFACE_POSITION and SURFACE_NORMAL, 4 components each, stride 32 bytes, which is
// the layout of SurfaceVertex (interop.h).
#ifndef FLUID_SURFACE_STAGES_HLSLI
#define FLUID_SURFACE_STAGES_HLSLI

// One point per corner of the marked bricks (an indirect draw of SurfaceCounts::draw).
struct SurfacePoint {
  uint item : SURFACE_ITEM;  // the corner: slot * FLUID_GROUP_BRICK + its index in the brick
  float4 clip : SV_Position;
};

struct SurfaceGsOut {
  float4 position : SURFACE_POSITION;  // xyz: m; w: the vertex's grid edge as uint bits
  float4 normal : SURFACE_NORMAL;      // xyz: unit normal out of the liquid; w: 0
  float4 clip : SV_Position;           // position.xyz, 1 (nothing is rasterised)
};

#endif  // FLUID_SURFACE_STAGES_HLSLI
