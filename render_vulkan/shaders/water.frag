#version 450
#extension GL_GOOGLE_include_directive : require
// water.frag - the liquid's surface, drawn over the opaque ground and blended with it. What
// the camera sees through a point of the surface is the ground below, dimmed by the water on
// the way: transmittance T = exp(-k d / v_y), d the depth of water over the ground there and
// v_y the view's steepness (shallow water lets the ground's colour through, deep water shows
// the body's blue); Schlick's fresnel reflects the sky at grazing angles, Blinn-Phong gives the
// highlight, and both are dimmed in the water's own shadow. Faces turned from the camera are
// drawn only where no face towards it lies in front (frame.light.w = 1: the inside, seen where
// the mesh is open at the domain's walls), opaque.
#include "scene_frame.glsl"

layout(location = 0) in vec3 world;
layout(location = 1) in vec3 world_normal;
layout(location = 0) out vec4 colour;

const float kViewAbsorption = 7.0;  // 1/m
const vec3 kBody = vec3(0.015, 0.11, 0.38);

void main() {
  vec3 v = normalize(frame.eye.xyz - world);
  vec3 n = normalize(world_normal);  // out of the liquid
  // The triangle's own normal, turned out of the liquid as the vertices' normals are.
  vec3 face = cross(dFdx(world), dFdy(world));
  if (dot(face, n) < 0.0) face = -face;
  bool towards = dot(face, v) >= 0.0;
  bool inside = frame.light.w > 0.5;
  if (towards == inside) discard;
  if (inside) n = -n;
  vec3 rel = relative(world);
  vec3 l = frame.light.xyz;
  vec3 h = normalize(l + v);
  float lit = light_through_water(rel);
  float diffuse = max(dot(n, l), 0.0) * lit;
  float ambient = 0.25 + 0.2 * n.y;
  float specular = pow(max(dot(n, h), 0.0), 120.0) * lit;
  float fresnel = 0.04 + 0.96 * pow(1.0 - max(dot(n, v), 0.0), 5.0);
  vec3 body = kBody * (ambient + 1.1 * diffuse);
  float depth = max(rel.y - ground_height(rel), 0.0);
  float t = inside ? 0.0 : exp(-kViewAbsorption * depth / max(v.y, 0.3));
  // Seen: T of the ground behind, fresnel of the sky, the rest of the body's colour.
  float alpha = 1.0 - t * (1.0 - fresnel);
  vec3 c = (body * (1.0 - t) * (1.0 - fresnel) + kSky * fresnel) / max(alpha, 1e-3) + vec3(specular);
  colour = vec4(display(c).rgb, alpha);
}
