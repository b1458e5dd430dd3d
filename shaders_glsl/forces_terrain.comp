#version 450
#extension GL_GOOGLE_include_directive : require
// The forces pass over a terrain: the walls' share of the density includes the ground (terrain.glsl).
#define FLUID_TERRAIN_SHARE 1
#include "forces_body.glsl"
