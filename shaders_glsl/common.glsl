// common.glsl - included by the geometry-shader route's GLSL stages (the only GLSL besides the
// render shaders: every compute pass is written once, in shaders_hlsl/): the interop header and
// the parameter block, as shaders_hlsl/common.hlsli declares them.
#define FLUID_GLSL
#include "fluid/interop.h"

layout(std140, binding = FLUID_SLOT_PARAMS) uniform ParamsBlock { SimParams P; };
