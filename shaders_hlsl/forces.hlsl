// Pressure force and viscosity, eq. (14) (METHOD.md §1; scene.h, PressureForce):
//   f_i^p = -rho_i sum_j m (p_i / rho_i^2 + p_j / rho_j^2) grad W_spiky   (conservative), or
//   f_i^p = -sum_j m (p_i + p_j) / (2 rho_j) grad W_spiky                 (eq. 11, FLUID_FLAG_PAPER_PRESSURE)
//   f_i^v = mu sum_j m (v_j - v_i) / rho_j lap W_visc,  a_i = (f_i^p + f_i^v) / rho_i + g
// With FLUID_FLAG_WALL_PRESSURE, the walls' share of the density pushes back (common.hlsli).
// Also the step maxima of |v| and |a| for the time-step bounds, reduced per group first.
// Compiled four times (Shaders.cmake): forces, and with
// FLUID_TERRAIN_SHARE (the ground's share, terrain.hlsli) and / or FLUID_INVISCID (mu = 0: no
// viscosity term) forces_terrain, forces_inviscid, forces_terrain_inviscid.
#include "common.hlsli"
StructuredBuffer<Particle> sorted : FLUID_SRV(FLUID_SLOT_SORTED);
StructuredBuffer<uint> cell_count : FLUID_SRV(FLUID_SLOT_CELL_COUNT);
StructuredBuffer<uint> cell_start : FLUID_SRV(FLUID_SLOT_CELL_START);
StructuredBuffer<float> density : FLUID_SRV(FLUID_SLOT_DENSITY);
StructuredBuffer<float> pressure : FLUID_SRV(FLUID_SLOT_PRESSURE);
RWStructuredBuffer<float4> accel : FLUID_UAV(FLUID_SLOT_ACCEL, 0);
RWStructuredBuffer<StepState> step_state : FLUID_UAV(FLUID_SLOT_STEP, 1);
#ifdef FLUID_TERRAIN_SHARE
#include "terrain.hlsli"
#endif

groupshared float s_speed[FLUID_GROUP_PARTICLES];
groupshared float s_accel[FLUID_GROUP_PARTICLES];

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID, uint3 lid3 : SV_GroupThreadID) {
  uint i = id.x, lid = lid3.x;
  float speed = 0.0, amag = 0.0;
  if (i < step_state[0].n_active) {
    float3 xi = sorted[i].position, vi = sorted[i].velocity;
    float rho_i = density[i], p_i = pressure[i];
    bool paper = paper_pressure();
    float3 fp = float3(0.0, 0.0, 0.0), fv = float3(0.0, 0.0, 0.0);
    int3 ci = cell_coord(xi);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          int3 cn = ci + int3(dx, dy, dz);
          if (!cell_inside(cn)) continue;
          uint c = cell_linear(cn);
          uint start = cell_start[c], end = start + cell_count[c];
          for (uint j = start; j < end; ++j) {
            if (j == i) continue;
            float3 r = xi - sorted[j].position;
            float r2 = dot(r, r);
            if (r2 >= P.h2) continue;
            float len = sqrt(r2);
            float q = len * P.inv_h;
            float rho_j = density[j], p_j = pressure[j];
            if (len > 0.0) {
              float d = 1.0 - q;
              // -grad W_spiky = spiky_scaled (1 - q)^2 r / |r|
              float c = paper ? P.mass * (p_i + p_j) / (2.0 * rho_j)
                              : P.mass * rho_i * (p_i / (rho_i * rho_i) + p_j / (rho_j * rho_j));
              fp += c * (P.spiky_scaled * d * d / len) * r;
            }
#ifndef FLUID_INVISCID  // the variant for mu = 0 leaves the viscosity term out
            if (P.viscosity > 0.0)
              fv += (P.viscosity * P.mass / rho_j * P.visc_scaled * (1.0 - q)) * (sorted[j].velocity - vi);
#endif
          }
        }
    if ((P.flags & FLUID_FLAG_WALL_PRESSURE) != 0u && p_i != 0.0) {
      // The wall's share of rho_i, pushed on by p_i: a = -s (p_i / rho_i^2) rho_0 grad(share), s = wall_push.
      float3 grad;
      float box = wall_share(xi, grad);
#ifdef FLUID_TERRAIN_SHARE
      float3 grad_t;
      float ground = terrain_share(xi, grad_t);
      grad = grad * (1.0 - ground) + (1.0 - box) * grad_t;  // of 1 - (1 - box)(1 - ground)
#endif
      fp -= (P.wall_push * p_i / rho_i * P.rest_density) * grad;
    }
    float3 a = (fp + fv) / rho_i + P.gravity.xyz;
    accel[i] = float4(a, 0.0);
    speed = length(vi);
    amag = length(a);
    // max() may drop a NaN: a non-finite value counts as infinite, so that it reaches dt.
    const float inf = asfloat(0x7f800000u);
    if (non_finite(speed)) speed = inf;
    if (non_finite(amag)) amag = inf;
  }
  s_speed[lid] = speed;
  s_accel[lid] = amag;
  GroupMemoryBarrierWithGroupSync();
  for (uint off = kGroupParticles / 2u; off > 0u; off >>= 1u) {
    if (lid < off) {
      s_speed[lid] = max(s_speed[lid], s_speed[lid + off]);
      s_accel[lid] = max(s_accel[lid], s_accel[lid + off]);
    }
    GroupMemoryBarrierWithGroupSync();
  }
  if (lid == 0u) {
    // Non-negative floats order like their bit patterns, so a uint max is a float max.
    InterlockedMax(step_state[0].max_speed_bits, asuint(s_speed[0]));
    InterlockedMax(step_state[0].max_accel_bits, asuint(s_accel[0]));
  }
}
