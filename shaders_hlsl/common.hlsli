// common.hlsli - included by every shader of this tree: the interop header, the parameter block
// and the grid helpers; kernels follow METHOD.md §1 in the scaled form documented in interop.h.
//
// Register convention (Shader Model 5, no Vulkan-only attributes): the parameter block is b0; a
// buffer a pass only reads (Access::Read in core/src/plan.cpp) is an SRV t<slot>, with the slot
// numbers of interop.h; a buffer it writes (Access::ReadWrite) a UAV. Under Direct3D 11
// (FLUID_D3D11) a pass's UAVs are u0, u1, ... in the order of its bindings in plan.cpp
// (Binding::reg, assign_registers): feature level 11_0 has 8 UAV registers, while the slots
// reach 28. Elsewhere (glslang's --hlsl-iomap for Vulkan, which maps register N of any class to
// SPIR-V binding N of set 0) a UAV is u<slot>, its Vulkan binding. Both backends check each
// compiled shader's registers against its pass when the device is made (D3DReflect; the Vulkan
// backend reads the SPIR-V, backend_vulkan/src/spirv_module.h).
#ifndef FLUID_COMMON_HLSLI
#define FLUID_COMMON_HLSLI

#define FLUID_HLSL
#include "fluid/interop.h"

// register(t<slot>) / register(u<slot>) from an interop.h slot macro (two levels, so that the
// macro expands before the paste).
#define FLUID_PASTE_(a, b) a##b
#define FLUID_PASTE(a, b) FLUID_PASTE_(a, b)
#define FLUID_SRV(slot) register(FLUID_PASTE(t, slot))  // Access::Read
#if defined(FLUID_D3D11)
#define FLUID_UAV(slot, reg) register(FLUID_PASTE(u, reg))  // Access::ReadWrite: the pass's reg-th UAV
#else
#define FLUID_UAV(slot, reg) register(FLUID_PASTE(u, slot))
#endif

cbuffer ParamsBlock : register(FLUID_PASTE(b, FLUID_SLOT_PARAMS)) { SimParams P; };

// The interop macros as unsigned constants, so that index arithmetic stays in uint.
static const uint kBrick = FLUID_BRICK;
static const uint kGroupBrick = FLUID_GROUP_BRICK;
static const uint kScanBlock = FLUID_SCAN_BLOCK;
static const uint kGroupParticles = FLUID_GROUP_PARTICLES;

// Plain Shader Model 5 for every compiler (fxc, vkd3d-shader, glslang): no isnan/isinf (not in
// vkd3d-shader 2.1, and a compiler that assumes finite floats may fold them), no store into a
// vector component chosen at run time (vkd3d-shader 2.1: E5017). Bit tests and selects instead.
bool non_finite(float x) { return (asuint(x) & 0x7fffffffu) >= 0x7f800000u; }  // NaN or +-inf
bool any_non_finite(float3 x) { return any((asuint(x) & 0x7fffffffu) >= 0x7f800000u); }
// v with component a (0, 1, 2) replaced by x.
float3 with_component(float3 v, uint a, float x) {
  return float3(a == 0u ? x : v.x, a == 1u ? x : v.y, a == 2u ? x : v.z);
}
uint3 with_component(uint3 v, uint a, uint x) {
  return uint3(a == 0u ? x : v.x, a == 1u ? x : v.y, a == 2u ? x : v.z);
}
// The unit step along axis a.
uint3 axis_step(uint a) { return with_component(uint3(0u, 0u, 0u), a, 1u); }

// Integer cell coordinates of a position, clamped into the grid.
int3 cell_coord(float3 x) {
  int3 c = int3(floor((x - P.domain_min.xyz) / P.cell_size));
  return clamp(c, int3(0, 0, 0), int3(P.grid_dims.xyz) - 1);
}

uint cell_linear(int3 c) {
  return uint(c.x) + P.grid_dims.x * (uint(c.y) + P.grid_dims.y * uint(c.z));
}

bool cell_inside(int3 c) {
  return all(c >= int3(0, 0, 0)) && all(c < int3(P.grid_dims.xyz));
}

// The box's share of a particle's density as a fraction of rho_0, and its gradient: the walls
// as liquid at rest density beyond them (kernels.h, wall_share, which this mirrors).
// The paper's pressure form (FLUID_FLAG_PAPER_PRESSURE): poly6 density and eq. 11; else spiky
// density and the conservative force (scene.h, PressureForce; kernels.h, DensityKernel).
bool paper_pressure() { return (P.flags & FLUID_FLAG_PAPER_PRESSURE) != 0u; }

float wall_fraction(float d) {  // Phi(d): the density kernel integrated over the half-space beyond d
  if (d >= P.h) return 0.0;
  if (!paper_pressure()) {  // spiky: u^5 (3 - 2u) / 2, u = 1 - q
    float u = 1.0 - max(d, 0.0) * P.inv_h;
    return 0.5 * u * u * u * u * u * (3.0 - 2.0 * u);
  }
  float q = max(d, 0.0) * P.inv_h, q2 = q * q;
  float g = q * (1.0 + q2 * (-4.0 / 3.0 + q2 * (6.0 / 5.0 + q2 * (-4.0 / 7.0 + q2 / 9.0))));
  return 0.5 - 315.0 / 256.0 * g;
}

float wall_slope(float d) {  // dPhi/dd
  if (d >= P.h) return 0.0;
  if (!paper_pressure()) {  // spiky: -(30 / h) (u^4 / 4 - u^5 / 5)
    float u = 1.0 - max(d, 0.0) * P.inv_h, u4 = u * u * u * u;
    return -30.0 * P.inv_h * (u4 / 4.0 - u4 * u / 5.0);
  }
  float q = max(d, 0.0) * P.inv_h, u = 1.0 - q * q;
  return -315.0 / 256.0 * P.inv_h * u * u * u * u;
}

float wall_share(float3 x, out float3 grad) {
  grad = float3(0.0, 0.0, 0.0);
  float f[6], df[6];
  float inside = 1.0;
  for (int a = 0; a < 3; ++a) {
    float dlo = x[a] - P.domain_min[a], dhi = P.domain_max[a] - x[a];
    f[2 * a] = 1.0 - P.wall_scale * wall_fraction(dlo);
    df[2 * a] = -P.wall_scale * wall_slope(dlo);
    f[2 * a + 1] = 1.0 - P.wall_scale * wall_fraction(dhi);
    df[2 * a + 1] = P.wall_scale * wall_slope(dhi);
    inside *= f[2 * a] * f[2 * a + 1];
  }
  for (int b = 0; b < 3; ++b) {
    float others = 1.0;
    for (int w = 0; w < 6; ++w)
      if (w / 2 != b) others *= f[w];
    grad = with_component(grad, uint(b), -others * (df[2 * b] * f[2 * b + 1] + f[2 * b] * df[2 * b + 1]));
  }
  return 1.0 - inside;
}

#endif  // FLUID_COMMON_HLSLI
