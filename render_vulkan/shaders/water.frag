#version 450
#extension GL_GOOGLE_include_directive : require
// water.frag - the liquid's surface: deep blue, Lambert and a sky/ground ambient under the
// light, Blinn-Phong specular, and Schlick's fresnel towards the sky colour at grazing angles.
// Opaque.
#include "scene_frame.glsl"

layout(location = 0) in vec3 world;
layout(location = 1) in vec3 world_normal;
layout(location = 0) out vec4 colour;

void main() {
  vec3 n = normalize(world_normal);
  if (!gl_FrontFacing) n = -n;
  vec3 v = normalize(frame.eye.xyz - world);
  vec3 l = frame.light.xyz;
  vec3 h = normalize(l + v);
  vec3 base = vec3(0.015, 0.11, 0.38);
  float diffuse = max(dot(n, l), 0.0);
  float ambient = 0.25 + 0.2 * n.y;
  float specular = pow(max(dot(n, h), 0.0), 120.0);
  float fresnel = 0.04 + 0.96 * pow(1.0 - max(dot(n, v), 0.0), 5.0);
  vec3 c = base * (ambient + 1.1 * diffuse);
  c = mix(c, kSky, 0.75 * fresnel) + vec3(1.0) * specular;
  colour = display(c);
}
