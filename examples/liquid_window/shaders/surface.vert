#version 450
// The simulation's surface mesh as it lies in its vertex buffer (fluid/interop.h, SurfaceVertex:
// position and unit normal as float4s, 32 bytes).
layout(location = 0) in vec4 in_position;
layout(location = 1) in vec4 in_normal;
layout(push_constant) uniform Push {
  mat4 view_proj;
  vec4 colour;
  float point_size;
} push;
layout(location = 0) out vec3 normal;
void main() {
  gl_Position = push.view_proj * vec4(in_position.xyz, 1.0);
  normal = in_normal.xyz;
}
