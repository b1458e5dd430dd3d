// The end of one DFSPH iteration (docs/method.md, "DFSPH"): the solve's error, the mean of the
// groups' sums (dfsph_update.hlsl) over the live particles (the divergence solve's times its dt:
// the density change over a step), and whether to go on. After iteration k it stops when
// (error <= tolerance and k >= its least iterations) or k = fluid.max_iterations, as
// SPlisHSPlasH's loops (the divergence solve's least is 1, the density solve's
// fluid.min_iterations): it then sets the solve's dispatches (this pass's among them) to no
// groups, so that the iterations recorded after it do nothing. One group:
// each thread sums every FLUID_GROUP_PARTICLES-th group's partial in order, then the rows, then
// the threads (a fixed order: the same bits run after run).
#include "common.hlsli"
StructuredBuffer<float> dfsph_partials : FLUID_SRV(FLUID_SLOT_DFSPH_PARTIALS);
RWStructuredBuffer<StepState> step_state : FLUID_UAV(FLUID_SLOT_STEP, 0);
RWStructuredBuffer<SolveState> solve : FLUID_UAV(FLUID_SLOT_SOLVE, 1);

#include "group_sum.hlsli"

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 lid3 : SV_GroupThreadID) {
  uint lid = lid3.x;
  uint n = step_state[0].n_active;
  uint groups = (n + kGroupParticles - 1u) / kGroupParticles;
  float sum = 0.0;
  for (uint g = lid; g < groups; g += kGroupParticles) sum += dfsph_partials[g];
  const float total = group_sum(lid, sum);
  if (lid != 0u) return;
  SolveState s = solve[0];
  float error = total / float(max(n, 1u));
#if defined(FLUID_DFSPH_DIVERGENCE)
  error *= step_state[0].dt > 0.0 ? step_state[0].dt : P.dt_max;
  float tolerance = P.divergence_error;
  uint least = 1u;
#else
  float tolerance = P.density_error;
  uint least = P.min_iterations;
#endif
  s.iteration += 1u;
  s.error = error;
  if ((error <= tolerance && s.iteration >= least) || s.iteration >= P.max_iterations) {
    s.dispatch.x = 0u;
    s.check.x = 0u;
    s.cells.x = 0u;
  }
  solve[0] = s;
#if defined(FLUID_DFSPH_DIVERGENCE)
  step_state[0].iterations_divergence = s.iteration;
  step_state[0].error_divergence = s.error;
#else
  step_state[0].iterations_density = s.iteration;
  step_state[0].error_density = s.error;
#endif
}
