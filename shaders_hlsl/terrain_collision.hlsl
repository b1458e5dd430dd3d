// Collision with the height map (docs/method.md §2, the paper's section 5). For a particle that
// moved on A -> B (A: sorted[i] before the step, B: particles[i] after it) and ends below the
// surface: a linear search along A -> B with a step of at most terrain_step horizontally finds
// the first pair of samples that straddles the surface, so that a segment crossing a thin ridge
// twice finds the first crossing; bisection between them down to terrain_tolerance gives C;
// then D = B + c ((C - B) . n) n and v' = v - c (v . n) n with n the normal at C. A last guard
// lifts D above the surface if the surface's curvature left it below.
#include "common.hlsli"
Buffer<float4> sorted : FLUID_SRV(FLUID_SLOT_SORTED);
RWStructuredBuffer<Particle> particles : FLUID_UAV(FLUID_SLOT_PARTICLES, 0);
StructuredBuffer<StepState> step_state : FLUID_SRV(FLUID_SLOT_STEP);
#include "terrain.hlsli"  // and the height and normal maps with their sampler

[numthreads(FLUID_GROUP_PARTICLES, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
  uint i = id.x;
  if (i >= step_state[0].n_active) return;
  float3 a = position_of(sorted, i), b = particles[i].position, v = particles[i].velocity;
  if (terrain_clearance(b) >= 0.0) return;
  float c = P.collision_c;
  float3 d;
  if (terrain_clearance(a) < 0.0) {
    // Already below at the start (seeded under the terrain): straight up onto the surface.
    d = b;
    float3 n = terrain_normal(b.xz);
    float vn = dot(v, n);
    if (vn < 0.0) v -= c * vn * n;
  } else {
    float horizontal = length(b.xz - a.xz);
    uint steps = uint(clamp(ceil(horizontal / P.terrain_step), 1.0, float(FLUID_TERRAIN_MAX_STEPS)));
    float3 lo = a, hi = b;
    for (uint k = 1u; k <= steps; ++k) {
      float3 p = lerp(a, b, float(k) / float(steps));
      if (terrain_clearance(p) < 0.0) {
        hi = p;
        break;
      }
      lo = p;
    }
    for (uint m = 0u; m < FLUID_TERRAIN_MAX_BISECTIONS && length(hi - lo) > P.terrain_tolerance; ++m) {
      float3 mid = 0.5 * (lo + hi);
      if (terrain_clearance(mid) < 0.0) hi = mid; else lo = mid;
    }
    float3 n = terrain_normal(lo.xz);  // C = lo, the above side of the last interval
    d = b + c * dot(lo - b, n) * n;
    float vn = dot(v, n);
    if (vn < 0.0) v -= c * vn * n;
  }
  // Inside the box in x and z, and above the surface wherever that puts it.
  d.xz = clamp(d.xz, P.domain_min.xz, P.domain_max.xz);
  float ground = terrain_height(d.xz);
  if (d.y < ground + P.terrain_eps) d.y = ground + P.terrain_eps;
  particles[i].position = d;
  particles[i].velocity = v;
}
