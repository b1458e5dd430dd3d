// group_sum.hlsli - the sum of a float over a group of FLUID_GROUP_PARTICLES threads, in a fixed
// order (the same bits run after run): the values in 8 rows, one thread a row, then thread 0 the
// rows; two barriers (on lavapipe a barrier costs as much as the rest: group_scan.hlsli). Call
// group_sum from every thread of the group; thread 0 gets the total, the others 0.
#ifndef FLUID_GROUP_SUM_HLSLI
#define FLUID_GROUP_SUM_HLSLI

groupshared float sum_values[FLUID_GROUP_PARTICLES];
groupshared float sum_rows[8];

float group_sum(uint lid, float value) {
  sum_values[lid] = value;
  GroupMemoryBarrierWithGroupSync();
  const uint row = kGroupParticles / 8u;
  if (lid < 8u) {
    float sum = 0.0;
    for (uint k = row * lid; k < row * (lid + 1u); ++k) sum += sum_values[k];
    sum_rows[lid] = sum;
  }
  GroupMemoryBarrierWithGroupSync();
  float total = 0.0;
  if (lid == 0u)
    for (uint r = 0u; r < 8u; ++r) total += sum_rows[r];
  return total;
}

#endif  // FLUID_GROUP_SUM_HLSLI
