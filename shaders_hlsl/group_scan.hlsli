// group_scan.hlsli - the exclusive prefix sum over a thread group, for the passes that number
// what each thread writes (the grid's and the surface's scans, the marching cubes' items).
// Before including it, define FLUID_SCAN_TYPE (uint or uint2) and FLUID_SCAN_SIZE (the group
// size: 16, 64 or 256). Call group_exclusive_scan from every thread of the group (it holds barriers).
//
// The values go in rows (16: 4 rows of 4; 64: 8 of 8; 256: 16 of 16): one thread a
// row scans it, one thread the rows' totals, three barriers in all. Hillis and Steele's scan takes
// 2 log2(size) + 1, and on lavapipe each barrier suspends and resumes every SIMD thread of the
// group: 13 barriers cost a 64-thread group about 9 us there, 8x what the rest of a scan costs
// (docs/results.md). Integer sums: the same values whichever way they are added up.
#ifndef FLUID_GROUP_SCAN_HLSLI
#define FLUID_GROUP_SCAN_HLSLI

#if !defined(FLUID_SCAN_TYPE) || !defined(FLUID_SCAN_SIZE)
#error "define FLUID_SCAN_TYPE and FLUID_SCAN_SIZE before including group_scan.hlsli"
#endif

static const uint kScanRows = FLUID_SCAN_SIZE == 16 ? 4u : FLUID_SCAN_SIZE == 64 ? 8u : 16u;
static const uint kScanRow = FLUID_SCAN_SIZE / kScanRows;  // values a row
groupshared FLUID_SCAN_TYPE scan_values[FLUID_SCAN_SIZE];
groupshared FLUID_SCAN_TYPE scan_rows[17];  // the rows' offsets, then the total

// The sum of v over the group's threads 0 .. lid - 1; total: over all of them.
FLUID_SCAN_TYPE group_exclusive_scan(uint lid, FLUID_SCAN_TYPE v, out FLUID_SCAN_TYPE total) {
  scan_values[lid] = v;
  GroupMemoryBarrierWithGroupSync();
  if (lid < kScanRows) {
    FLUID_SCAN_TYPE sum = (FLUID_SCAN_TYPE)0;
    for (uint k = kScanRow * lid; k < kScanRow * (lid + 1u); ++k) {
      FLUID_SCAN_TYPE x = scan_values[k];
      scan_values[k] = sum;
      sum += x;
    }
    scan_rows[lid] = sum;
  }
  GroupMemoryBarrierWithGroupSync();
  if (lid == 0u) {
    FLUID_SCAN_TYPE sum = (FLUID_SCAN_TYPE)0;
    for (uint r = 0u; r < kScanRows; ++r) {
      FLUID_SCAN_TYPE x = scan_rows[r];
      scan_rows[r] = sum;
      sum += x;
    }
    scan_rows[kScanRows] = sum;
  }
  GroupMemoryBarrierWithGroupSync();
  total = scan_rows[kScanRows];
  return scan_values[lid] + scan_rows[lid / kScanRow];
}

#endif  // FLUID_GROUP_SCAN_HLSLI
