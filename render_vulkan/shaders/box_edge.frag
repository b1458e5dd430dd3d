#version 450
#extension GL_GOOGLE_include_directive : require
// box_edge.frag - the domain's edges, dark grey.
#include "scene_frame.glsl"

layout(location = 0) out vec4 colour;

void main() { colour = display(vec3(0.12)); }
