#version 450
// The paper's route to the surface, drawn: the geometry stage's triangles shaded with a
// directional light from above (Lambert and an ambient term), lit on both sides.
layout(location = 0) in vec4 g_position;
layout(location = 1) in vec4 g_normal;
layout(location = 0) out vec4 colour;

void main() {
  vec3 n = normalize(g_normal.xyz);
  if (!gl_FrontFacing) n = -n;
  const vec3 light = normalize(vec3(0.4, 0.8, 0.3));
  const vec3 water = vec3(0.16, 0.42, 0.78);
  colour = vec4(water * (0.3 + 0.7 * max(dot(n, light), 0.0)), 1.0);
}
