#version 450
#extension GL_GOOGLE_include_directive : require
// The forces pass without a terrain (see forces_body.glsl).
#include "forces_body.glsl"
