// For test_d3d11_platform.cpp: 4096 threads count themselves into 16 bins of a
// RWStructuredBuffer<uint> with InterlockedAdd, as grid_count.hlsl counts particles per cell, and
// keep the value each got back (its rank in the bin). An earlier probe with other DXBC saw most
// counts wrong under Wine; with vkd3d-shader's DXBC they must all be right.
RWStructuredBuffer<uint> bins : register(u0);
RWStructuredBuffer<uint> ranks : register(u1);
[numthreads(128, 1, 1)] void main(uint3 id : SV_DispatchThreadID) {
  uint before;
  InterlockedAdd(bins[(id.x * 7u) % 16u], 1u, before);
  ranks[id.x] = before;
}
