#version 450
// The simulation's surface mesh as it lies in its vertex buffer (fluid/interop.h, SurfaceVertex:
// position and unit normal as float4s, 32 bytes).
layout(location = 0) in vec4 in_position;
layout(location = 1) in vec4 in_normal;
layout(push_constant) uniform Push {
  mat4 view_proj;
  vec4 colour;
  vec4 eye;    // xyz: the camera's position
  vec4 light;  // xyz: towards the sun (unit)
  float point_size;
} push;
layout(location = 0) out vec3 normal;
layout(location = 1) out vec3 world;
void main() {
  gl_Position = push.view_proj * vec4(in_position.xyz, 1.0);
  normal = in_normal.xyz;
  world = in_position.xyz;
}
