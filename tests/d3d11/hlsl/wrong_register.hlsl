// For the error tests of test_d3d11.cpp, compiled at build time like shaders_hlsl/: a stand-in
// for grid_clear (whose pass binds u0 cell_count, u1 step) that reads an SRV t5 the pass does not bind.
#include "common.hlsli"
StructuredBuffer<uint> c : register(t5);
RWStructuredBuffer<StepState> o : register(u1);
[numthreads(256, 1, 1)] void main(uint3 id : SV_DispatchThreadID) { o[0].n_active = c[id.x] + P.n_particles; }
