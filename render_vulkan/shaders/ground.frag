#version 450
#extension GL_GOOGLE_include_directive : require
// ground.frag - the terrain or the floor, coloured by what its slope says it is: flat ground
// (a road, a ledge, a pool's bed) dark grey, with faint 10 cm checks for scale; moderate slopes
// (a ditch's banks, a boulder's shoulders) grass green; steep faces (a curb, a cliff, a pit's
// walls) pale concrete. Lambert under one directional light, dimmed by the water above it
// towards the light (the liquid's shadow), plus a sky/ground ambient.
#include "scene_frame.glsl"

layout(location = 0) in vec3 world;
layout(location = 1) in vec3 world_normal;
layout(location = 0) out vec4 colour;

const vec3 kFlat = vec3(0.30, 0.30, 0.31);
const vec3 kBank = vec3(0.26, 0.40, 0.16);
const vec3 kSteep = vec3(0.74, 0.72, 0.67);

void main() {
  vec3 n = normalize(world_normal);
  if (!gl_FrontFacing) n = -n;
  vec3 rel = relative(world);
  ivec3 cell = ivec3(floor(rel / 0.1));
  float check = ((cell.x + cell.z) & 1) == 0 ? 1.0 : 0.92;
  float slope = abs(n.y);  // cosine of the slope's angle
  vec3 base = mix(kSteep, kBank, smoothstep(0.55, 0.75, slope));
  base = mix(base, kFlat * check, smoothstep(0.93, 0.97, slope));
  float diffuse = max(dot(n, frame.light.xyz), 0.0) * light_through_water(rel);
  float ambient = 0.30 + 0.15 * n.y;
  colour = display(base * (ambient + 0.85 * diffuse));
}
