// The step's dt: time.dt, or the smallest of its bounds (docs/method.md §1 and "DFSPH"), and
// which one it was (StepState::dt_bound):
//   WCSPH  cfl h / (c_s + |v|max), cfl sqrt(h / |a|max), the viscous bound, dt_max
//   DFSPH  cfl 0.4 l / (|v|max + dt' |a|max) (the CFL on the particle diameter l, SPlisHSPlasH's
//          form, with the speed the step's non-pressure forces can reach, dt' the last step's dt
//          or dt_max), sqrt(eta l / |a|max) (the force bound: the step's non-pressure forces
//          compress a particle's neighbourhood by about |a| dt^2 / l, at most the density solve's
//          tolerance eta), the viscous bound, the surface-tension bound, dt_max
#include "common.hlsli"
RWStructuredBuffer<StepState> step_state : FLUID_UAV(FLUID_SLOT_STEP, 0);

[numthreads(FLUID_GROUP_SINGLE, 1, 1)]
void main() {
  if ((P.flags & FLUID_FLAG_ADAPTIVE_DT) == 0u) {
    step_state[0].dt = P.dt_fixed;
    step_state[0].dt_bound = FLUID_DT_FIXED;
    return;
  }
  float vmax = asfloat(step_state[0].max_speed_bits), amax = asfloat(step_state[0].max_accel_bits);
  float dt = P.dt_max;
  uint bound = FLUID_DT_MAX;
  if ((P.flags & FLUID_FLAG_DFSPH) != 0u) {
    float last = step_state[0].dt > 0.0 ? step_state[0].dt : P.dt_max;
    float speed = vmax + last * amax;
    if (speed > 0.0) {
      float cfl = P.cfl * 0.4 * P.spacing / speed;
      if (cfl < dt) {
        dt = cfl;
        bound = FLUID_DT_CFL;
      }
    }
    if (amax > 0.0) {
      float force = sqrt(P.density_error * P.spacing / amax);
      if (force < dt) {
        dt = force;
        bound = FLUID_DT_FORCE;
      }
    }
    if (P.dt_tension > 0.0 && P.dt_tension < dt) {
      dt = P.dt_tension;
      bound = FLUID_DT_TENSION;
    }
  } else {
    float cfl = P.cfl * P.h / (P.sound_speed + vmax);
    if (cfl < dt) {
      dt = cfl;
      bound = FLUID_DT_CFL;
    }
    if (amax > 0.0) {
      float force = P.cfl * sqrt(P.h / amax);
      if (force < dt) {
        dt = force;
        bound = FLUID_DT_FORCE;
      }
    }
  }
  float mu = max(P.viscosity, P.boundary_viscosity);  // the liquid's and the boundary's friction
  if (mu > 0.0) {
    float viscous = P.visc_lambda * P.h2 * P.rest_density / mu;
    if (viscous < dt) {
      dt = viscous;
      bound = FLUID_DT_VISCOUS;
    }
  }
  step_state[0].dt = dt;
  step_state[0].dt_bound = bound;
}
