// Pressure force and viscosity, eq. (14) (docs/method.md §1; scene.h, PressureForce):
//   f_i^p = -rho_i sum_j m (p_i / rho_i^2 + p_j / rho_j^2) grad W_cubic   (conservative), or
//   f_i^p = -sum_j m (p_i + p_j) / (2 rho_j) grad W_spiky                 (eq. 11, FLUID_FLAG_PAPER_PRESSURE)
//   f_i^v = mu sum_j m (v_j - v_i) / rho_j lap W_visc - rho_i sum_j m Pi_ij grad W,
//   a_i = (f_i^p + f_i^v) / rho_i + g, Pi_ij Monaghan's artificial viscosity where v_ij . r_ij < 0:
//   Pi_ij = -alpha c_s mu_ij / rho_ij, mu_ij = (h/2) v_ij . r_ij / (r^2 + 0.01 (h/2)^2)
// With FLUID_FLAG_BOUNDARY the same sums over the boundary samples b (boundary.h) at their
// pressure p_b (boundary_pressure.hlsl), rho_b = rho_0 + p_b / k, and the friction mu_b with
// the wall at rest.
// Also the step maxima of |v| and |a| for the time-step bounds, reduced per group first.
// With FLUID_TENSION, surface tension and adhesion (Akinci et al. 2013), per unit mass:
//   -gamma sum_j K_ij (m C(r) r / |r| + n_i - n_j), K_ij = 2 rho_0 / (rho_i + rho_j), and
//   -beta sum_b m A(r) r / |r| (kernels.h, cohesion / adhesion; n from particle_normals.hlsl).
// Compiled eight times (shaders.def): forces, and with FLUID_INVISCID (mu = 0: no viscosity term
// between particles) and / or FLUID_TENSION forces_inviscid, forces_tension, forces_tension_inviscid;
// each also with FLUID_DFSPH (forces_dfsph, ...): the DFSPH solver's non-pressure forces, on the
// velocities after its divergence solve (dfsph_velocity), without the pressure terms and the
// artificial viscosity (the solves do their work), the boundary's friction at rho_b = rho_0, and
// XSPH's velocity smoothing (P.xsph / dt') sum_j (m / rho_j) (v_j - v_i) W_cubic, dt' the last
// step's dt (dt_max before the first), as an acceleration; and for the density solve's source
// (dfsph_density_init.hlsl) the density's rate of change per rho_0 on those velocities,
// D_i = V sum_j (v_i - v_j) . grad W_ij + v_i . G_i, into dfsph_source (G_i: dfsph_boundary_grad).
#include "common.hlsli"
Buffer<float4> sorted : FLUID_SRV(FLUID_SLOT_SORTED);
StructuredBuffer<uint> cell_count : FLUID_SRV(FLUID_SLOT_CELL_COUNT);
Buffer<uint> cell_start : FLUID_SRV(FLUID_SLOT_CELL_START);
Buffer<float> density : FLUID_SRV(FLUID_SLOT_DENSITY);
RWStructuredBuffer<float4> accel : FLUID_UAV(FLUID_SLOT_ACCEL, 0);
RWStructuredBuffer<StepState> step_state : FLUID_UAV(FLUID_SLOT_STEP, 1);
Buffer<float4> boundary : FLUID_SRV(FLUID_SLOT_BOUNDARY);
Buffer<uint> boundary_start : FLUID_SRV(FLUID_SLOT_BOUNDARY_START);
Buffer<uint> boundary_count : FLUID_SRV(FLUID_SLOT_BOUNDARY_COUNT);
#ifdef FLUID_DFSPH
Buffer<float4> dfsph_velocity : FLUID_SRV(FLUID_SLOT_DFSPH_VELOCITY);
Buffer<float4> dfsph_boundary_grad : FLUID_SRV(FLUID_SLOT_DFSPH_BOUNDARY_GRAD);
RWStructuredBuffer<float> dfsph_source : FLUID_UAV(FLUID_SLOT_DFSPH_SOURCE, 2);
float3 velocity_at(uint j) { return dfsph_velocity[j].xyz; }
#else
StructuredBuffer<float> boundary_pressure : FLUID_SRV(FLUID_SLOT_BOUNDARY_PRESSURE);
float3 velocity_at(uint j) { return velocity_of(sorted, j); }
#endif
#ifdef FLUID_TENSION
StructuredBuffer<float4> particle_normal : FLUID_SRV(FLUID_SLOT_PARTICLE_NORMAL);

// Akinci et al.'s c(q) and a(q) (kernels.h): C = tension.z c(q), A = tension.w a(q).
float cohesion_c(float q) {
  float d = 1.0 - q, c = d * d * d * q * q * q;
  return q > 0.5 ? c : 2.0 * c - 1.0 / 64.0;
}
float adhesion_a(float q) { return q > 0.5 ? pow(max(-4.0 * q * q + 6.0 * q - 2.0, 0.0), 0.25) : 0.0; }
#endif

Buffer<uint4> neighbours : FLUID_SRV(FLUID_SLOT_NEIGHBOURS);  // row masks (common.hlsli)
StructuredBuffer<uint> neighbour_count : FLUID_SRV(FLUID_SLOT_NEIGHBOUR_COUNT);
Buffer<uint> boundary_near : FLUID_SRV(FLUID_SLOT_BOUNDARY_NEAR);

groupshared float s_speed[FLUID_GROUP_PARTICLES];
groupshared float s_accel[FLUID_GROUP_PARTICLES];
groupshared float s_row_speed[8];  // the maxima of rows of FLUID_GROUP_PARTICLES / 8
groupshared float s_row_accel[8];

// Particle i's state, for its pairs.
struct Self {
  float3 x, v, n;  // n: the surface tension's normal (FLUID_TENSION)
  float rho, p;
  float xsph;  // DFSPH: rho_i P.xsph / dt' (0: none)
  bool paper;
};

// The pressure term's coefficient for a partner (a particle or a boundary sample) at (rho_j, p_j):
// the force is this times -grad W.
float pressure_coefficient(Self s, float rho_j, float p_j) {
  return s.paper ? P.mass * (s.p + p_j) / (2.0 * rho_j)
                 : P.mass * s.rho * (s.p / (s.rho * s.rho) + p_j / (rho_j * rho_j));
}

// Liquid particle j's share (j != i): pressure fp, viscosities fv, surface tension ft, XSPH fx
// (DFSPH: in fx.w the sum of (v_i - v_j) . grad W_ij).
void liquid_pair(Self s, uint j, inout float3 fp, inout float3 fv, inout float3 ft, inout float4 fx) {
  float3 r = s.x - position_of(sorted, j);
  float r2 = dot(r, r);
  if (r2 >= P.h2) return;
  float len = sqrt(r2);
  float q = len * P.inv_h;
  float rho_j = density[j];
  float3 vj = velocity_at(j);
#ifndef FLUID_DFSPH
  float p_j = pressure_of(rho_j);  // (the density pass's p_j, bit for bit)
  // -grad W = grad_w r, for the pressure term and the artificial viscosity alike.
  float grad_w = len > 0.0 ? pressure_grad(q, s.paper) / len : 0.0;
  if (len > 0.0) fp += pressure_coefficient(s, rho_j, p_j) * grad_w * r;
  float vr = dot(s.v - vj, r);
  if (P.artificial_viscosity > 0.0 && vr < 0.0 && len > 0.0) {
    float hs = 0.5 * P.h, mu_ij = hs * vr / (r2 + 0.01 * hs * hs);
    float pi_ij = -P.artificial_viscosity * P.sound_speed * mu_ij / (0.5 * (s.rho + rho_j));
    fv += (s.rho * P.mass * pi_ij * grad_w) * r;
  }
#endif
#ifdef FLUID_DFSPH
  if (s.xsph > 0.0)
    fx.xyz += (s.xsph * P.mass / rho_j * P.cubic_scaled * density_w(r2 * P.inv_h * P.inv_h, false)) * (vj - s.v);
  if (len > 0.0) fx.w -= dot(s.v - vj, (pressure_grad(q, false) / len) * r);  // grad W = -pressure_grad r / |r|
#endif
#ifndef FLUID_INVISCID  // the variant for mu = 0 leaves the viscosity term out
  if (P.viscosity > 0.0) fv += (P.viscosity * P.mass / rho_j * P.visc_scaled * (1.0 - q)) * (vj - s.v);
#endif
#ifdef FLUID_TENSION
  if (P.tension.x > 0.0 && len > 0.0) {
    float kij = 2.0 * P.rest_density / (s.rho + rho_j);
    ft -= (kij * P.tension.x) * ((P.mass * P.tension.z * cohesion_c(q) / len) * r + (s.n - particle_normal[j].xyz));
  }
#endif
}

// Boundary sample b's share: pressure and friction fb, adhesion ft.
void boundary_pair(Self s, uint b, inout float3 fb, inout float3 ft) {
  float3 r = s.x - boundary[b].xyz;
  float r2 = dot(r, r);
  if (r2 >= P.h2) return;
  float len = sqrt(r2);
  float q = len * P.inv_h;
#ifdef FLUID_DFSPH
  float rho_b = P.rest_density;
#else
  float p_b = boundary_pressure[b];
  float rho_b = P.rest_density + p_b / P.stiffness;
  if (len > 0.0) fb += pressure_coefficient(s, rho_b, p_b) * (pressure_grad(q, s.paper) / len) * r;
#endif
  if (P.boundary_viscosity > 0.0) fb -= (P.boundary_viscosity * P.mass / rho_b * P.visc_scaled * (1.0 - q)) * s.v;
#ifdef FLUID_TENSION
  if (P.tension.y > 0.0 && len > 0.0) ft -= (P.tension.y * P.mass * P.tension.w * adhesion_a(q) / len) * r;
#endif
}

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID, uint3 lid3 : SV_GroupThreadID) {
  uint i = id.x, lid = lid3.x;
  float speed = 0.0, amag = 0.0;
  if (i < step_state[0].n_active) {
    Self s;
    s.x = position_of(sorted, i);
    s.v = velocity_at(i);
    s.rho = density[i];
    s.p = pressure_of(s.rho);
    s.paper = paper_pressure();
    float dt_last = step_state[0].dt > 0.0 ? step_state[0].dt : P.dt_max;
    s.xsph = P.xsph > 0.0 ? s.rho * P.xsph / dt_last : 0.0;
#ifdef FLUID_TENSION
    s.n = particle_normal[i].xyz;
#else
    s.n = float3(0.0, 0.0, 0.0);
#endif
    float3 xi = s.x, vi = s.v;
    float rho_i = s.rho;
    bool walls = (P.flags & FLUID_FLAG_BOUNDARY) != 0u;
    float3 fp = float3(0.0, 0.0, 0.0), fv = float3(0.0, 0.0, 0.0), fb = float3(0.0, 0.0, 0.0);
    float3 ft = float3(0.0, 0.0, 0.0);  // surface tension and adhesion, per unit mass
    float4 fx = float4(0.0, 0.0, 0.0, 0.0);  // DFSPH: XSPH's smoothing; the divergence (w)
    int3 ci = cell_coord(xi);
    // The liquid: the density pass's record (common.hlsli), or, for a particle with a row of more
    // candidates than a mask holds, the cells' candidates in the same order (the same sums, bit
    // for bit).
    uint count = neighbour_count[i];
    if (neighbours_listed(count)) {
      NeighbourWalk walk = start_neighbours(i, ci);
      uint j;
      for (uint k = 0u; k < count && next_neighbour(neighbours, cell_start, walk, j); ++k)
        liquid_pair(s, j, fp, fv, ft, fx);
    } else {
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy) {
          uint c0, c1;
          if (!neighbour_row(ci, dy, dz, c0, c1)) continue;
          uint start = cell_start[c0], end = cell_start[c1] + cell_count[c1];
          for (uint j = start; j < end; ++j)
            if (j != i) liquid_pair(s, j, fp, fv, ft, fx);
        }
    }
    // The boundary samples, from the cells (none within a cell of most of the liquid).
    if (walls && boundary_near[cell_linear(ci)] != 0u)
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy) {
          uint c0, c1;
          if (!neighbour_row(ci, dy, dz, c0, c1)) continue;
          uint bstart = boundary_start[c0], bend = boundary_start[c1] + boundary_count[c1];
          for (uint b = bstart; b < bend; ++b) boundary_pair(s, b, fb, ft);
        }
    float3 a = (fp + fv + fb) / rho_i + ft + P.gravity.xyz;
    // XSPH blends a particle's velocity with its neighbours' (by about xsph a step, whatever dt):
    // it raises no speed and needs no bound on dt, so |a|max leaves it out (as an acceleration it
    // grows as 1 / dt, and the force bound would chase it down).
    accel[i] = float4(a + fx.xyz / rho_i, 0.0);
#ifdef FLUID_DFSPH
    dfsph_source[i] = P.volume * fx.w + dot(vi, dfsph_boundary_grad[i].xyz);
#endif
    speed = length(vi);
    amag = length(a);
    // max() may drop a NaN: a non-finite value counts as infinite, so that it reaches dt.
    const float inf = asfloat(0x7f800000u);
    if (non_finite(speed)) speed = inf;
    if (non_finite(amag)) amag = inf;
  }
  // The group's maxima in rows (two barriers: on lavapipe a barrier costs as much as the rest;
  // group_scan.hlsli), then one atomic each. Neither value is a NaN, so the order of max() is free.
  s_speed[lid] = speed;
  s_accel[lid] = amag;
  GroupMemoryBarrierWithGroupSync();
  const uint row = kGroupParticles / 8u;
  if (lid < 8u) {
    float ms = s_speed[row * lid], ma = s_accel[row * lid];
    for (uint k = row * lid + 1u; k < row * (lid + 1u); ++k) {
      ms = max(ms, s_speed[k]);
      ma = max(ma, s_accel[k]);
    }
    s_row_speed[lid] = ms;
    s_row_accel[lid] = ma;
  }
  GroupMemoryBarrierWithGroupSync();
  if (lid == 0u) {
    float ms = s_row_speed[0], ma = s_row_accel[0];
    for (uint r = 1u; r < 8u; ++r) {
      ms = max(ms, s_row_speed[r]);
      ma = max(ma, s_row_accel[r]);
    }
    // Non-negative floats order like their bit patterns, so a uint max is a float max.
    InterlockedMax(step_state[0].max_speed_bits, asuint(ms));
    InterlockedMax(step_state[0].max_accel_bits, asuint(ma));
  }
}
