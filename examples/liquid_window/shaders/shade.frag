#version 450
// The liquid as water: a deep blue body under the sun (Lambert and a sky ambient), Schlick's
// fresnel towards the sky at grazing angles, a Blinn-Phong highlight; lit from both sides.
// Opaque: this program draws no ground to see through to.
layout(location = 0) in vec3 normal;
layout(location = 1) in vec3 world;
layout(push_constant) uniform Push {
  mat4 view_proj;
  vec4 colour;
  vec4 eye;    // xyz: the camera's position
  vec4 light;  // xyz: towards the sun (unit)
  float point_size;
} push;
layout(location = 0) out vec4 out_colour;
void main() {
  vec3 n = length(normal) > 0.0 ? normalize(normal) : vec3(0.0, 1.0, 0.0);
  vec3 v = normalize(push.eye.xyz - world);
  if (dot(n, v) < 0.0) n = -n;
  vec3 l = push.light.xyz;
  float diffuse = max(dot(n, l), 0.0);
  float specular = pow(max(dot(n, normalize(l + v)), 0.0), 120.0);
  float fresnel = 0.04 + 0.96 * pow(1.0 - max(dot(n, v), 0.0), 5.0);
  const vec3 sky = vec3(0.55, 0.66, 0.80);
  vec3 c = push.colour.rgb * (0.25 + 0.2 * n.y + 1.1 * diffuse);
  c = mix(c, sky, 0.75 * fresnel) + vec3(specular);
  out_colour = vec4(pow(clamp(c, 0.0, 1.0), vec3(1.0 / 2.2)), 1.0);  // the target is UNORM
}
