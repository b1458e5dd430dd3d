// The DFSPH density solve's start (docs/method.md, "DFSPH"; SPlisHSPlasH's pressureSolve):
// with the predicted velocities v*_i = v_i + dt a_i (v_i after the divergence solve, a_i the
// non-pressure acceleration of the forces pass), the predicted density per rho_0
//   rho*_i / rho_0 = rho_i / rho_0 + dt (V sum_j (v*_i - v*_j) . grad W_ij + v*_i . G_i)
// (G_i = V sum_b grad W_ib: dfsph_boundary_grad, from the factor pass)
// and the warm start kappa_i = 0.5 min(warm_i, 0.00025) / dt^2 where rho*_i > rho_0, else 0.
// Thread 0 starts the solve's loop, as dfsph_factor.hlsl does the divergence solve's.
#define FLUID_PAIRS_LIQUID_ONLY
#include "dfsph.hlsli"
Buffer<float4> dfsph_boundary_grad : FLUID_SRV(FLUID_SLOT_DFSPH_BOUNDARY_GRAD);
Buffer<float> density : FLUID_SRV(FLUID_SLOT_DENSITY);
StructuredBuffer<float4> accel : FLUID_SRV(FLUID_SLOT_ACCEL);
Buffer<float4> dfsph_velocity : FLUID_SRV(FLUID_SLOT_DFSPH_VELOCITY);
StructuredBuffer<float2> dfsph_warm : FLUID_SRV(FLUID_SLOT_DFSPH_WARM);
StructuredBuffer<StepState> step_state : FLUID_SRV(FLUID_SLOT_STEP);
RWStructuredBuffer<float> dfsph_source : FLUID_UAV(FLUID_SLOT_DFSPH_SOURCE, 0);
RWBuffer<float> dfsph_kappa : FLUID_UAV(FLUID_SLOT_DFSPH_KAPPA, 1);
RWStructuredBuffer<SolveState> solve : FLUID_UAV(FLUID_SLOT_SOLVE, 2);

struct Pairs {
  float3 x, v;
  float dt;
  float div;
};
void liquid_pair(inout Pairs p, uint j) {
  float3 vj = dfsph_velocity[j].xyz + p.dt * accel[j].xyz;
  p.div += dot(p.v - vj, grad_w(p.x - position_of(sorted, j)));
}
#include "dfsph_pairs.hlsli"

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint i = id.x;
  uint n = step_state[0].n_active;
  if (i == 0u) solve[0] = started_solve(n);
  if (i >= n) return;
  Pairs p;
  p.dt = step_state[0].dt;
  p.x = position_of(sorted, i);
  p.v = dfsph_velocity[i].xyz + p.dt * accel[i].xyz;
  p.div = 0.0;
  for_pairs(i, p.x, p);
  float adv = density[i] / P.rest_density + p.dt * (P.volume * p.div + dot(p.v, dfsph_boundary_grad[i].xyz));
  dfsph_source[i] = adv;
  dfsph_kappa[i] = adv > 1.0 ? 0.5 * min(dfsph_warm[id_of(i)].y, 0.00025) / (p.dt * p.dt) : 0.0;
}
