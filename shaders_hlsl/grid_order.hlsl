// Counting sort, step 4: each cell's particles in the order of their ids. grid_count's ranks
// come from an atomic counter and follow the threads' timing; sorted by id, the order within a
// cell, and with it every sum over neighbours, is the same run after run (the CPU reference
// orders its cells the same way). One thread per cell, an insertion sort: a cell holds about 8
// particles at h = 2 spacings. A cell of more than FLUID_MAX_ORDERED (a liquid compressed many
// times over, which only a blown-up run has) keeps the atomic order rather than take a thread
// for a quadratic time.
#include "common.hlsli"
StructuredBuffer<uint> cell_count : FLUID_SRV(FLUID_SLOT_CELL_COUNT);
Buffer<uint> cell_start : FLUID_SRV(FLUID_SLOT_CELL_START);
// Loaded and stored in place, so viewed as R32_FLOAT (plan.cpp): Direct3D 11 at feature level
// 11_0 loads typed UAVs of one 32-bit channel only. Particle k is floats 8k .. 8k + 7, the two
// float4 texels the other passes read (common.hlsli): position, id bits, velocity, pad.
RWBuffer<float> sorted : FLUID_UAV(FLUID_SLOT_SORTED, 0);

struct Texels {
  float4 a, b;
};
Texels load_particle(uint k) {
  uint o = 8u * k;
  Texels t;
  t.a = float4(sorted[o], sorted[o + 1u], sorted[o + 2u], sorted[o + 3u]);
  t.b = float4(sorted[o + 4u], sorted[o + 5u], sorted[o + 6u], sorted[o + 7u]);
  return t;
}
void store_particle(uint k, Texels t) {
  uint o = 8u * k;
  sorted[o] = t.a.x;
  sorted[o + 1u] = t.a.y;
  sorted[o + 2u] = t.a.z;
  sorted[o + 3u] = t.a.w;
  sorted[o + 4u] = t.b.x;
  sorted[o + 5u] = t.b.y;
  sorted[o + 6u] = t.b.z;
  sorted[o + 7u] = t.b.w;
}
uint id_at(uint k) { return asuint(sorted[8u * k + 3u]); }

[numthreads(FLUID_GROUP_CELLS, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint c = id.x;
  if (c >= P.grid_dims.w) return;
  uint start = cell_start[c], count = cell_count[c];
  if (count < 2u || count > FLUID_MAX_ORDERED) return;
  uint end = start + count;
  for (uint k = start + 1u; k < end; ++k) {
    Texels p = load_particle(k);
    uint pid = asuint(p.a.w), j = k;
    while (j > start) {
      if (id_at(j - 1u) <= pid) break;
      store_particle(j, load_particle(j - 1u));
      --j;
    }
    store_particle(j, p);
  }
}
