#version 450
#extension GL_GOOGLE_include_directive : require
// The density pass without a terrain (see density_body.glsl).
#include "density_body.glsl"
