#version 450
#extension GL_GOOGLE_include_directive : require
// The forces pass over a terrain, for mu = 0: no viscosity term (see forces_body.glsl).
#define FLUID_TERRAIN_SHARE 1
#define FLUID_INVISCID 1
#include "forces_body.glsl"
