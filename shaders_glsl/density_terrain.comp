#version 450
#extension GL_GOOGLE_include_directive : require
// The density pass over a terrain: the walls' share of the density includes the ground (terrain.glsl).
#define FLUID_TERRAIN_SHARE 1
#include "density_body.glsl"
