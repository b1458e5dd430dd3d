// Zero the per-cell counts, and the step maxima that the forces pass accumulates.
#include "common.hlsli"
RWStructuredBuffer<uint> cell_count : FLUID_UAV(FLUID_SLOT_CELL_COUNT, 0);
RWStructuredBuffer<StepState> step_state : FLUID_UAV(FLUID_SLOT_STEP, 1);

[numthreads(FLUID_GROUP_CELLS, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint c = id.x;
  if (c == 0u) {
    step_state[0].max_speed_bits = 0u;
    step_state[0].max_accel_bits = 0u;
  }
  if (c < P.grid_dims.w) cell_count[c] = 0u;
}
