// One Jacobi update of a DFSPH solve's kappas (docs/method.md, "DFSPH"; SPlisHSPlasH's
// pressureSolveIteration and divergenceSolveIteration, relaxed by 1/2):
//   (A kappa)_i = dt^e (V sum_j (a_i - a_j) . grad W_ij + a_i . G_i),  G_i = V sum_b grad W_ib
//   (dfsph_boundary_grad, from the factor pass: no walk over the boundary samples here)
//   kappa_i = max(kappa_i - 0.5 (s_i - (A kappa)_i) alpha_i / dt^e, 0)
// the density solve (e = 2): s_i = 1 - rho*_i / rho_0; the divergence solve
// (FLUID_DFSPH_DIVERGENCE, e = 1): s_i = -(the density's rate of change per rho_0), with the
// divergence solve's dt. The error is the residual's compressive part, -min(s_i - (A kappa)_i, 0)
// (for the divergence solve 0 where a particle has fewer than FLUID_DFSPH_MIN_NEIGHBOURS, its
// source -1: dfsph_factor.hlsl), summed
// per group into dfsph_partials in a fixed order (dfsph_check.hlsl takes the mean).
#define FLUID_PAIRS_LIQUID_ONLY
#include "dfsph.hlsli"
Buffer<float4> dfsph_boundary_grad : FLUID_SRV(FLUID_SLOT_DFSPH_BOUNDARY_GRAD);
Buffer<float4> dfsph_accel : FLUID_SRV(FLUID_SLOT_DFSPH_ACCEL);
StructuredBuffer<float> dfsph_factor : FLUID_SRV(FLUID_SLOT_DFSPH_FACTOR);
StructuredBuffer<float> dfsph_source : FLUID_SRV(FLUID_SLOT_DFSPH_SOURCE);
RWBuffer<float> dfsph_kappa : FLUID_UAV(FLUID_SLOT_DFSPH_KAPPA, 0);
RWStructuredBuffer<float> dfsph_partials : FLUID_UAV(FLUID_SLOT_DFSPH_PARTIALS, 1);
StructuredBuffer<StepState> step_state : FLUID_SRV(FLUID_SLOT_STEP);

#include "group_sum.hlsli"

struct Pairs {
  float3 x, a;
  float ap;
};
void liquid_pair(inout Pairs p, uint j) { p.ap += dot(p.a - dfsph_accel[j].xyz, grad_w(p.x - position_of(sorted, j))); }
#include "dfsph_pairs.hlsli"

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID, uint3 lid3 : SV_GroupThreadID, uint3 gid : SV_GroupID) {
  uint i = id.x, lid = lid3.x;
  float error = 0.0;
  if (i < step_state[0].n_active) {
    Pairs p;
    p.x = position_of(sorted, i);
    p.a = dfsph_accel[i].xyz;
    p.ap = 0.0;
    for_pairs(i, p.x, p);
#if defined(FLUID_DFSPH_DIVERGENCE)
    float dt_e = divergence_dt(step_state[0]);
    float source = dfsph_source[i];
    float s = -max(source, 0.0);
#else
    float dt = step_state[0].dt, dt_e = dt * dt;
    float s = 1.0 - dfsph_source[i];
#endif
    float ap = dt_e * (P.volume * p.ap + dot(p.a, dfsph_boundary_grad[i].xyz));
    float residual = min(s - ap, 0.0);
#if defined(FLUID_DFSPH_DIVERGENCE)
    if (source < 0.0) residual = 0.0;
#endif
    dfsph_kappa[i] = max(dfsph_kappa[i] - 0.5 * (s - ap) * dfsph_factor[i] / dt_e, 0.0);
    error = -residual;
  }
  const float sum = group_sum(lid, error);  // a fixed order
  if (lid == 0u) dfsph_partials[gid.x] = sum;
}
