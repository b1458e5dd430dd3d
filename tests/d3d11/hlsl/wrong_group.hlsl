// For test_d3d11.cpp: grid_clear's groups are 256 threads; this has 64.
#include "common.hlsli"
RWStructuredBuffer<uint> c : register(u0);
[numthreads(64, 1, 1)] void main(uint3 id : SV_DispatchThreadID) { c[id.x] = P.n_particles; }
