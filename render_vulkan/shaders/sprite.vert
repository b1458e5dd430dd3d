#version 450
#extension GL_GOOGLE_include_directive : require
// sprite.vert - one camera-facing quad per particle (instanced, six vertices from
// gl_VertexIndex), of the particle's radius, carrying its speed for the colour ramp.
#include "scene_frame.glsl"

layout(location = 0) in vec4 particle;  // xyz: position (relative); w: speed, m/s
layout(location = 0) out vec2 corner;
layout(location = 1) out float speed;

const vec2 kCorners[6] = vec2[](vec2(-1, -1), vec2(1, -1), vec2(1, 1), vec2(-1, -1), vec2(1, 1), vec2(-1, 1));

void main() {
  corner = kCorners[gl_VertexIndex];
  speed = particle.w;
  vec3 p = particle.xyz + frame.eye.w * (corner.x * frame.right.xyz + corner.y * frame.up.xyz);
  gl_Position = frame.view_proj * vec4(p, 1.0);
}
