// For test_d3d11_platform.cpp: one write through each of the UAV registers u0 and u8 (u8 exists
// from feature level 11_1 on). Under Wine 8 (Debian 12), whose d3d11 reports 11_1, the write to
// u8 is silently dropped: why the backend asks for 11_0 and keeps every pass within u0-u7.
RWStructuredBuffer<uint> low : register(u0);
RWStructuredBuffer<uint> high : register(u8);
[numthreads(64, 1, 1)] void main(uint3 id : SV_DispatchThreadID) {
  low[id.x] = id.x + 1u;
  high[id.x] = id.x + 1u;
}
