#version 450
// The simulation's particles as they lie in its particle buffer (fluid/interop.h, gpu::Particle:
// position at byte 0, 32 bytes a particle), drawn as points.
layout(location = 0) in vec3 in_position;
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
  gl_Position = push.view_proj * vec4(in_position, 1.0);
  gl_PointSize = push.point_size;
  normal = vec3(0.0, 1.0, 0.0);
  world = in_position;
}
