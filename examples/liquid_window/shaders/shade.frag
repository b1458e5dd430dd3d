#version 450
layout(location = 0) in vec3 normal;
layout(push_constant) uniform Push {
  mat4 view_proj;
  vec4 colour;
  float point_size;
} push;
layout(location = 0) out vec4 out_colour;
void main() {
  vec3 n = length(normal) > 0.0 ? normalize(normal) : vec3(0.0, 1.0, 0.0);
  float lambert = abs(dot(n, normalize(vec3(0.4, 1.0, 0.3))));
  out_colour = vec4(push.colour.rgb * (0.3 + 0.7 * lambert), 1.0);
}
