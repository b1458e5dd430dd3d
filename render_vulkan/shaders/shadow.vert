#version 450
#extension GL_GOOGLE_include_directive : require
// shadow.vert - the water's surface into its depth map seen from the light (scene_draw.cpp's
// shadow pass, depth only).
#include "scene_frame.glsl"

layout(location = 0) in vec3 position;

void main() { gl_Position = lighting.shadow_proj * vec4(relative(position), 1.0); }
