#version 450
// height_map.vert - orthographic view from above for backend_vulkan/src/height_render.cpp.
// Positions arrive relative to (min.x, top, min.z); x -> clip x, z -> clip y, and depth grows
// downwards from `top`, so that with a LESS test the highest surface wins.

layout(location = 0) in vec3 position;

layout(push_constant) uniform Projection {
  vec4 scale;   // (2 / width_x, 2 / width_z, -1 / (top - floor), 0)
  vec4 offset;  // (-1, -1, 0, 0)
} projection;

void main() {
  gl_Position = vec4(position.xzy * projection.scale.xyz + projection.offset.xyz, 1.0);
}
