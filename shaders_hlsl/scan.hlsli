// scan.hlsli - the one exclusive prefix sum of the plan, in three passes (scan_local.hlsl,
// scan_blocks.hlsl, scan_add.hlsl), bound by role (FLUID_SLOT_SCAN_IN, _OUT, _BLOCK_SUMS) to the
// resources each PassDesc names (plan.cpp):
//   the grid's (no define): the cell counts (uint) into the cells' first particles, a typed
//     RWBuffer<uint> the neighbour loops fetch, over the grid's cells;
//   the surface's (FLUID_SCAN_PAIRS): uint2 values over the surface grid's bricks, the brick
//     marks into slots and the slots' vertex and triangle totals into bases.
// Integer sums: the same values whichever way they are added up.
#ifndef FLUID_SCAN_HLSLI
#define FLUID_SCAN_HLSLI

#include "common.hlsli"

#if defined(FLUID_SCAN_PAIRS)
#include "surface.hlsli"
#define FLUID_SCAN_TYPE uint2
#define FLUID_SCAN_VALUES StructuredBuffer<uint2>
#define FLUID_SCAN_PREFIX RWStructuredBuffer<uint2>
#else
#define FLUID_SCAN_TYPE uint
#define FLUID_SCAN_VALUES StructuredBuffer<uint>
#define FLUID_SCAN_PREFIX RWBuffer<uint>
#endif
#define FLUID_SCAN_SIZE FLUID_SCAN_BLOCK

// The values' count and their blocks' (the parameter block's, read where they are used).
uint scan_count() {
#if defined(FLUID_SCAN_PAIRS)
  return S.brick_dims.w;
#else
  return P.grid_dims.w;
#endif
}
uint scan_blocks() {
#if defined(FLUID_SCAN_PAIRS)
  return S.n_scan_blocks;
#else
  return P.n_scan_blocks;
#endif
}

#endif  // FLUID_SCAN_HLSLI
