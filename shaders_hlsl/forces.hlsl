// The forces pass without a terrain (see forces_body.hlsli).
#include "forces_body.hlsli"
