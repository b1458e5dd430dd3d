// The density pass without a terrain (see density_body.hlsli).
#include "density_body.hlsli"
