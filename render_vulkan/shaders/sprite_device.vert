#version 450
#extension GL_GOOGLE_include_directive : require
// sprite_device.vert - sprite.vert for particles drawn where the simulation keeps them (the
// backend's particle buffer, gpu::Particle of interop.h: position at byte 0, velocity at 16, in
// world coordinates): the frame's push constants are then in world coordinates too.
#include "scene_frame.glsl"

layout(location = 0) in vec3 position;
layout(location = 1) in vec3 velocity;
layout(location = 0) out vec2 corner;
layout(location = 1) out float speed;

const vec2 kCorners[6] = vec2[](vec2(-1, -1), vec2(1, -1), vec2(1, 1), vec2(-1, -1), vec2(1, 1), vec2(-1, 1));

void main() {
  corner = kCorners[gl_VertexIndex];
  speed = length(velocity);
  vec3 p = position + frame.eye.w * (corner.x * frame.right.xyz + corner.y * frame.up.xyz);
  gl_Position = frame.view_proj * vec4(p, 1.0);
}
