#version 450
// overlay.vert - 2D triangles over the picture (the viewer's text), already in clip space.

layout(location = 0) in vec2 position;
layout(location = 1) in vec4 vertex_colour;
layout(location = 0) out vec4 colour;

void main() {
  colour = vertex_colour;
  gl_Position = vec4(position, 0.0, 1.0);
}
