// dfsph.hlsli - what the DFSPH passes share (docs/method.md, "DFSPH"; Bender and Koschier 2015,
// 2017, in the form of SPlisHSPlasH's TimeStepDFSPH): the particles, the neighbour grid and
// record, the boundary samples, and the kernel's gradient. Every particle and boundary sample has
// the volume V = m / rho_0 (P.volume); kappa_i is the solve's p_i / rho_i^2 per rho_0, so that the
// pressure acceleration is a_i = -V sum_j (kappa_i + kappa_j) grad W_ij - V sum_b 2 kappa_i grad W_ib
// (Akinci et al. 2012's boundary samples, the liquid's kappa mirrored onto them: dfsph_accel.hlsl).
//
// A pass includes this, declares its struct Pairs with liquid_pair(inout Pairs, uint j) and
// boundary_pair(inout Pairs, uint b), then includes dfsph_pairs.hlsli for for_pairs().
#ifndef FLUID_DFSPH_HLSLI
#define FLUID_DFSPH_HLSLI
#include "common.hlsli"
Buffer<float4> sorted : FLUID_SRV(FLUID_SLOT_SORTED);
StructuredBuffer<uint> cell_count : FLUID_SRV(FLUID_SLOT_CELL_COUNT);
Buffer<uint> cell_start : FLUID_SRV(FLUID_SLOT_CELL_START);
Buffer<uint4> neighbours : FLUID_SRV(FLUID_SLOT_NEIGHBOURS);  // row masks (common.hlsli)
StructuredBuffer<uint> neighbour_count : FLUID_SRV(FLUID_SLOT_NEIGHBOUR_COUNT);
Buffer<float4> boundary : FLUID_SRV(FLUID_SLOT_BOUNDARY);
Buffer<uint> boundary_start : FLUID_SRV(FLUID_SLOT_BOUNDARY_START);
Buffer<uint> boundary_count : FLUID_SRV(FLUID_SLOT_BOUNDARY_COUNT);
Buffer<uint> boundary_near : FLUID_SRV(FLUID_SLOT_BOUNDARY_NEAR);

// grad W_ij of the cubic spline for r = x_i - x_j: zero at r = 0 and from h on.
float3 grad_w(float3 r) {
  float r2 = dot(r, r);
  if (r2 >= P.h2 || r2 <= 0.0) return float3(0.0, 0.0, 0.0);
  float len = sqrt(r2);
  return (-pressure_grad(len * P.inv_h, false) / len) * r;
}

// The divergence solve runs at the start of the step with the last step's dt (the step's own is
// chosen after it, from the velocities it leaves); the first step has none yet and takes dt_max
// (its liquid is at rest, so that the solve has nothing to do).
float divergence_dt(StepState st) { return st.dt > 0.0 ? st.dt : P.dt_max; }

// The groups of FLUID_GROUP_PARTICLES that cover the live particles: a solve's dispatch.
uint live_groups(uint n_active) { return (n_active + kGroupParticles - 1u) / kGroupParticles; }

// A solve's loop as its start pass leaves it: the next iteration dispatched over the live
// particles, its check too (none without particles), no iteration run yet.
SolveState started_solve(uint n_active) {
  SolveState s;
  s.dispatch = uint4(live_groups(n_active), 1u, 1u, 0u);
  s.check = uint4(n_active > 0u ? 1u : 0u, 1u, 1u, 0u);
  s.cells = uint4(n_active > 0u ? (P.grid_dims.w + FLUID_GROUP_CELLS - 1u) / FLUID_GROUP_CELLS : 0u, 1u, 1u, 0u);
  s.iteration = 0u;
  s.error = 0.0;
  s.pad1 = 0u;
  s.pad2 = 0u;
  return s;
}

// The particle id of sorted[i] (its warm-start values are kept by id: the order changes each step).
uint id_of(uint i) { return asuint(sorted[2u * i].w); }

#endif  // FLUID_DFSPH_HLSLI
