#version 450
#extension GL_GOOGLE_include_directive : require
// box_lines.vert - the domain's edges as a line list.
#include "scene_frame.glsl"

layout(location = 0) in vec3 position;

void main() { gl_Position = frame.view_proj * vec4(position, 1.0); }
