// The DFSPH density solve's start (docs/method.md, "DFSPH"; SPlisHSPlasH's pressureSolve), one
// particle a thread, without a walk: the predicted density per rho_0 of the velocities
// v*_i = v_i + dt a_i (v_i after the divergence solve, a_i the non-pressure acceleration),
//   rho*_i / rho_0 = rho_i / rho_0 + dt D_i + dt^2 (V sum_j (a_i - a_j) . grad W_ij + a_i . G_i),
// is taken apart: the solve's source is rho_i / rho_0 + dt D_i (D_i = V sum_j (v_i - v_j) . grad W_ij
// + v_i . G_i, the forces pass's), and the density solve's accelerations carry a_i (dfsph_accel.hlsl),
// so that each update's residual is that of rho*_i. The warm start
// kappa_i = 0.5 min(warm_i, 0.00025) / dt^2 where the prediction without the neighbours' a_j,
// rho_i / rho_0 + dt D_i + dt^2 a_i . G_i (all of it for gravity alone), exceeds 1, else 0.
// Thread 0 starts the solve's loop, as dfsph_factor.hlsl does the divergence solve's.
#include "dfsph.hlsli"
Buffer<float4> dfsph_boundary_grad : FLUID_SRV(FLUID_SLOT_DFSPH_BOUNDARY_GRAD);
Buffer<float> density : FLUID_SRV(FLUID_SLOT_DENSITY);
StructuredBuffer<float4> accel : FLUID_SRV(FLUID_SLOT_ACCEL);
StructuredBuffer<float2> dfsph_warm : FLUID_SRV(FLUID_SLOT_DFSPH_WARM);
StructuredBuffer<StepState> step_state : FLUID_SRV(FLUID_SLOT_STEP);
RWStructuredBuffer<float> dfsph_source : FLUID_UAV(FLUID_SLOT_DFSPH_SOURCE, 0);
RWBuffer<float> dfsph_kappa : FLUID_UAV(FLUID_SLOT_DFSPH_KAPPA, 1);
RWStructuredBuffer<SolveState> solve : FLUID_UAV(FLUID_SLOT_SOLVE, 2);

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint i = id.x;
  uint n = step_state[0].n_active;
  if (i == 0u) solve[0] = started_solve(n);
  if (i >= n) return;
  float dt = step_state[0].dt;
  float source = density[i] / P.rest_density + dt * dfsph_source[i];
  dfsph_source[i] = source;
  float predicted = source + (dt * dt) * dot(accel[i].xyz, dfsph_boundary_grad[i].xyz);
  dfsph_kappa[i] = predicted > 1.0 ? 0.5 * min(dfsph_warm[id_of(i)].y, 0.00025) / (dt * dt) : 0.0;
}
