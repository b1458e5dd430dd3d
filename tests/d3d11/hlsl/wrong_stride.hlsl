// For test_d3d11.cpp: grid_clear's u1 is the 48-byte StepState; this declares 4-byte elements there.
#include "common.hlsli"
RWStructuredBuffer<uint> o : register(u1);
[numthreads(256, 1, 1)] void main(uint3 id : SV_DispatchThreadID) { o[id.x] = P.n_particles; }
