#version 450
#extension GL_GOOGLE_include_directive : require
// mesh.vert - an indexed triangle mesh with per-vertex normals (the ground and the liquid's
// surface), positions relative to the domain's centre.
#include "scene_frame.glsl"

layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 0) out vec3 world;
layout(location = 1) out vec3 world_normal;

void main() {
  world = position;
  world_normal = normal;
  gl_Position = frame.view_proj * vec4(position, 1.0);
}
