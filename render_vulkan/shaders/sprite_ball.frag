#version 450
#extension GL_GOOGLE_include_directive : require
// sprite_ball.frag - a particle as a lit sphere (impostor: the quad's disc, with the sphere's
// normal), coloured by speed: blue at rest, through cyan and yellow, to red at the ramp's top.
#include "scene_frame.glsl"

layout(location = 0) in vec2 corner;
layout(location = 1) in float speed;
layout(location = 0) out vec4 colour;

vec3 ramp(float t) {
  const vec3 stops[4] = vec3[](vec3(0.05, 0.15, 0.80), vec3(0.05, 0.70, 0.80), vec3(0.95, 0.85, 0.10), vec3(0.85, 0.08, 0.04));
  float s = clamp(t, 0.0, 1.0) * 3.0;
  int i = min(int(s), 2);
  return mix(stops[i], stops[i + 1], s - float(i));
}

void main() {
  float r2 = dot(corner, corner);
  if (r2 > 1.0) discard;
  vec3 towards_eye = cross(frame.right.xyz, frame.up.xyz);
  vec3 n = corner.x * frame.right.xyz + corner.y * frame.up.xyz + sqrt(1.0 - r2) * towards_eye;
  float diffuse = max(dot(n, frame.light.xyz), 0.0);
  colour = display(ramp(speed * frame.right.w) * (0.35 + 0.75 * diffuse));
}
