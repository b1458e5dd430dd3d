// DFSPH's factor and the divergence solve's start (docs/method.md, "DFSPH"; Bender and Koschier
// 2017, eq. 11; SPlisHSPlasH's computeDFSPHFactor and divergenceSolve):
//   alpha_i = 1 / (|sum_j V grad W_ij + sum_b V grad W_ib|^2 + sum_j |V grad W_ij|^2)  (0 below 1e-5)
//   s_i = max(sum_j V (v_i - v_j) . grad W_ij + sum_b V v_i . grad W_ib, 0), the density's rate
//         of change per rho_0 (-1 for a particle with fewer than FLUID_DFSPH_MIN_NEIGHBOURS: its
//         source is 0 and the divergence solve leaves its residual out)
//   G_i = sum_b V grad W_ib, the boundary's share of the later sums (dfsph_boundary_grad)
//   kappa_i = 0.5 min(warm_i, 0.5) / dt where s_i > 0, else 0   (warm start: last step's kappa dt)
// Thread 0 also starts the solve's loop: its dispatch over the live particles, iteration 0.
#include "dfsph.hlsli"
StructuredBuffer<StepState> step_state : FLUID_SRV(FLUID_SLOT_STEP);
RWStructuredBuffer<float> dfsph_factor : FLUID_UAV(FLUID_SLOT_DFSPH_FACTOR, 0);
RWStructuredBuffer<float> dfsph_source : FLUID_UAV(FLUID_SLOT_DFSPH_SOURCE, 1);
RWBuffer<float> dfsph_kappa : FLUID_UAV(FLUID_SLOT_DFSPH_KAPPA, 2);
StructuredBuffer<float2> dfsph_warm : FLUID_SRV(FLUID_SLOT_DFSPH_WARM);
RWStructuredBuffer<SolveState> solve : FLUID_UAV(FLUID_SLOT_SOLVE, 3);
RWBuffer<float4> dfsph_boundary_grad : FLUID_UAV(FLUID_SLOT_DFSPH_BOUNDARY_GRAD, 4);

struct Pairs {
  float3 x, v;
  float3 grad;  // sum V grad W over the liquid
  float3 grad_b;  // sum V grad W over the boundary
  float grad2;  // sum |V grad W|^2 over the liquid
  float div;
  uint near;  // boundary samples within h
};
void liquid_pair(inout Pairs a, uint j) {
  float3 g = P.volume * grad_w(a.x - position_of(sorted, j));
  a.grad += g;
  a.grad2 += dot(g, g);
  a.div += dot(a.v - velocity_of(sorted, j), g);
}
void boundary_pair(inout Pairs a, uint b) {
  float3 r = a.x - boundary[b].xyz;
  if (dot(r, r) >= P.h2) return;
  ++a.near;
  a.grad_b += P.volume * grad_w(r);
}
#include "dfsph_pairs.hlsli"

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint i = id.x;
  uint n = step_state[0].n_active;
  if (i == 0u) solve[0] = started_solve(n);
  if (i >= n) return;
  Pairs a;
  a.x = position_of(sorted, i);
  a.v = velocity_of(sorted, i);
  a.grad = float3(0.0, 0.0, 0.0);
  a.grad_b = float3(0.0, 0.0, 0.0);
  a.grad2 = 0.0;
  a.div = 0.0;
  a.near = 0u;
  for_pairs(i, a.x, a);
  float3 grad = a.grad + a.grad_b;
  float sum = dot(grad, grad) + a.grad2;
  dfsph_factor[i] = sum > 1e-5 ? 1.0 / sum : 0.0;
  dfsph_boundary_grad[i] = float4(a.grad_b, 0.0);
  uint near = (neighbour_count[i] & ~FLUID_NEIGHBOURS_UNLISTED) + a.near;
  float s = max(a.div + dot(a.v, a.grad_b), 0.0);
  dfsph_source[i] = near < FLUID_DFSPH_MIN_NEIGHBOURS ? -1.0 : s;
  if (near < FLUID_DFSPH_MIN_NEIGHBOURS) s = 0.0;
  dfsph_kappa[i] = s > 0.0 ? 0.5 * min(dfsph_warm[id_of(i)].x, 0.5) / divergence_dt(step_state[0]) : 0.0;
}
