// DFSPH's pressure acceleration of the solve's kappas (docs/method.md, "DFSPH"; SPlisHSPlasH's
// computePressureAccel, Akinci et al. 2012's boundary):
//   a_i = -V sum_j (kappa_i + kappa_j) grad W_ij - V sum_b (kappa_i + kappa_b) grad W_ib
// with each boundary sample's kappa_b interpolated from the liquid around it (boundary_pressure.hlsl, its DFSPH variants;
// docs/method.md, "DFSPH", has the boundaries measured: Akinci et al. 2012's kappa_i alone leaves
// a seeded tank stirring, a kappa_b mirrored per pair pumps energy in along the walls)
// Compiled four times (shaders.def):
//   dfsph_accel             a_i plus the non-pressure acceleration (accel) into dfsph_accel, for
//                           the density solve's update pass (its residual is then rho*'s:
//                           dfsph_density_init.hlsl)
//   dfsph_divergence_accel  (FLUID_DFSPH_DIVERGENCE) the same for the divergence solve
//   dfsph_divergence_apply  (FLUID_DFSPH_APPLY) the divergence solve's end: v_i + dt a_i into
//                           dfsph_velocity, warm_i.x = kappa_i dt (dt: the divergence solve's)
//   dfsph_integrate         (FLUID_DFSPH_INTEGRATE) the density solve's end and the step's
//                           integration: v_i = v_i + dt (a_i^nonpressure + a_i), x_i += dt v_i into
//                           particles[i], warm_i.y = kappa_i dt^2, and p_i = rho_0 kappa_i (the
//                           snapshot's pressure: the density pass's state equation is not DFSPH's)
#include "dfsph.hlsli"
Buffer<float> dfsph_kappa : FLUID_SRV(FLUID_SLOT_DFSPH_KAPPA);
StructuredBuffer<float> dfsph_boundary_kappa : FLUID_SRV(FLUID_SLOT_DFSPH_BOUNDARY_KAPPA);
StructuredBuffer<StepState> step_state : FLUID_SRV(FLUID_SLOT_STEP);
#if defined(FLUID_DFSPH_APPLY)
RWBuffer<float4> dfsph_velocity : FLUID_UAV(FLUID_SLOT_DFSPH_VELOCITY, 0);
RWStructuredBuffer<float2> dfsph_warm : FLUID_UAV(FLUID_SLOT_DFSPH_WARM, 1);
#elif defined(FLUID_DFSPH_INTEGRATE)
RWStructuredBuffer<Particle> particles : FLUID_UAV(FLUID_SLOT_PARTICLES, 0);
RWStructuredBuffer<float> pressure : FLUID_UAV(FLUID_SLOT_PRESSURE, 1);
StructuredBuffer<float4> accel : FLUID_SRV(FLUID_SLOT_ACCEL);
Buffer<float4> dfsph_velocity : FLUID_SRV(FLUID_SLOT_DFSPH_VELOCITY);
RWStructuredBuffer<float2> dfsph_warm : FLUID_UAV(FLUID_SLOT_DFSPH_WARM, 2);
#elif defined(FLUID_DFSPH_DIVERGENCE)
RWBuffer<float4> dfsph_accel : FLUID_UAV(FLUID_SLOT_DFSPH_ACCEL, 0);
#else
RWBuffer<float4> dfsph_accel : FLUID_UAV(FLUID_SLOT_DFSPH_ACCEL, 0);
StructuredBuffer<float4> accel : FLUID_SRV(FLUID_SLOT_ACCEL);
#endif

struct Pairs {
  float3 x;
  float kappa;
  float3 a;
};
void liquid_pair(inout Pairs p, uint j) {
  p.a -= (P.volume * (p.kappa + dfsph_kappa[j])) * grad_w(p.x - position_of(sorted, j));
}
void boundary_pair(inout Pairs p, uint b) {
  p.a -= (P.volume * (p.kappa + dfsph_boundary_kappa[b])) * grad_w(p.x - boundary[b].xyz);
}
#include "dfsph_pairs.hlsli"

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint i = id.x;
  if (i >= step_state[0].n_active) return;
  Pairs p;
  p.x = position_of(sorted, i);
  p.kappa = dfsph_kappa[i];
  p.a = float3(0.0, 0.0, 0.0);
  for_pairs(i, p.x, p);
#if defined(FLUID_DFSPH_APPLY)
  float dt = divergence_dt(step_state[0]);
  dfsph_velocity[i] = float4(velocity_of(sorted, i) + dt * p.a, 0.0);
  dfsph_warm[id_of(i)].x = p.kappa * dt;
#elif defined(FLUID_DFSPH_INTEGRATE)
  float dt = step_state[0].dt;
  Particle q = particle_of(sorted, i);
  q.velocity = dfsph_velocity[i].xyz + dt * (accel[i].xyz + p.a);
  q.position += dt * q.velocity;
  particles[i] = q;
  dfsph_warm[q.id].y = p.kappa * (dt * dt);
  pressure[i] = P.rest_density * p.kappa;  // the density solve's pressure, p = rho_0 kappa
#elif defined(FLUID_DFSPH_DIVERGENCE)
  dfsph_accel[i] = float4(p.a, 0.0);
#else
  dfsph_accel[i] = float4(p.a + accel[i].xyz, 0.0);
#endif
}
