// The forces pass without a terrain, for mu = 0: no viscosity term (see forces_body.hlsli).
#define FLUID_INVISCID 1
#include "forces_body.hlsli"
