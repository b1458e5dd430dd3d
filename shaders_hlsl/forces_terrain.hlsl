// The forces pass over a terrain: the walls' share of the density includes the ground (terrain.hlsli).
#define FLUID_TERRAIN_SHARE 1
#include "forces_body.hlsli"
