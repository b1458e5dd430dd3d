#version 450
#extension GL_GOOGLE_include_directive : require
// ground.frag - the terrain or the floor: a neutral stone colour with 10 cm checks for scale,
// steep faces (curbs, ditch and pit walls, cliffs) in a paler concrete, so that they read as
// edges from any side; Lambert under one directional light plus a sky/ground ambient.
#include "scene_frame.glsl"

layout(location = 0) in vec3 world;
layout(location = 1) in vec3 world_normal;
layout(location = 0) out vec4 colour;

void main() {
  vec3 n = normalize(world_normal);
  if (!gl_FrontFacing) n = -n;
  ivec3 cell = ivec3(floor(world / 0.1));
  float check = ((cell.x + cell.z) & 1) == 0 ? 1.0 : 0.9;
  vec3 base = vec3(0.48, 0.44, 0.38) * check;
  float steep = 1.0 - smoothstep(0.55, 0.85, abs(n.y));
  base = mix(base, vec3(0.74, 0.72, 0.68), steep);
  float diffuse = max(dot(n, frame.light.xyz), 0.0);
  float ambient = 0.30 + 0.15 * n.y;
  colour = display(base * (ambient + 0.85 * diffuse));
}
