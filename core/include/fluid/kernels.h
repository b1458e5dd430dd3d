// kernels.h - the SPH smoothing kernels of METHOD.md §1 (Müller et al. 2003), in double.
// The shaders implement the same formulas from the same coefficients (SimParams).
#pragma once

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <numbers>

namespace fluid::kernels {

inline double poly6_coef(double h) { return 315.0 / (64.0 * std::numbers::pi * std::pow(h, 9)); }
inline double spiky_grad_coef(double h) { return 45.0 / (std::numbers::pi * std::pow(h, 6)); }
inline double visc_lap_coef(double h) { return 45.0 / (std::numbers::pi * std::pow(h, 6)); }

// W_poly6(r, h) = 315 / (64 pi h^9) (h^2 - |r|^2)^3 for |r| <= h, else 0; takes |r|^2.
inline double poly6(double r2, double h) {
  const double h2 = h * h;
  if (r2 >= h2) return 0.0;
  const double d = h2 - r2;
  return poly6_coef(h) * d * d * d;
}

// grad W_spiky(r, h) = -45 / (pi h^6) (h - |r|)^2 r / |r|; zero at r = 0 and beyond h.
inline glm::dvec3 spiky_grad(const glm::dvec3& r, double h) {
  const double len = glm::length(r);
  if (len >= h || len <= 0.0) return glm::dvec3(0.0);
  const double d = h - len;
  return -spiky_grad_coef(h) * d * d * (r / len);
}

// W_spiky(r, h) = 15 / (pi h^6) (h - |r|)^3 for |r| <= h, else 0; takes |r|. The density kernel of
// the conservative pressure force (scene.h, PressureForce), whose gradient is grad W_spiky.
inline double spiky_coef(double h) { return 15.0 / (std::numbers::pi * std::pow(h, 6)); }
inline double spiky(double len, double h) {
  if (len >= h) return 0.0;
  const double d = h - len;
  return spiky_coef(h) * d * d * d;
}

// The kernel of the density sum: poly6 with the paper's eq. (11), spiky with the conservative
// pressure force. Takes |r|^2.
enum class DensityKernel { Poly6, Spiky };
inline double density_kernel(DensityKernel k, double r2, double h) {
  return k == DensityKernel::Poly6 ? poly6(r2, h) : spiky(std::sqrt(r2), h);
}

// lap W_visc(r, h) = 45 / (pi h^6) (h - |r|) for |r| <= h, else 0; takes |r|.
inline double visc_lap(double len, double h) {
  if (len >= h) return 0.0;
  return visc_lap_coef(h) * (h - len);
}

// ---- walls as liquid at rest density beyond them ------------------------------------------------
// A particle at distance d < h from a wall misses the neighbours the wall takes away. Treating
// the space beyond a wall as liquid at rho_0 gives them back in closed form: the integral of
// W_poly6 over the half-space beyond a plane at distance d (q = d / h) is
//   Phi(d) = 1/2 - 315/256 (q - 4q^3/3 + 6q^5/5 - 4q^7/7 + q^9/9),  dPhi/dd = -315/(256 h) (1 - q^2)^4.
inline double wall_density_fraction(double d, double h) {
  if (d >= h) return 0.0;
  const double q = d > 0.0 ? d / h : 0.0, q2 = q * q;
  const double g = q * (1.0 + q2 * (-4.0 / 3.0 + q2 * (6.0 / 5.0 + q2 * (-4.0 / 7.0 + q2 / 9.0))));
  return 0.5 - 315.0 / 256.0 * g;
}

inline double wall_density_slope(double d, double h) {
  if (d >= h) return 0.0;
  const double q = d > 0.0 ? d / h : 0.0, u = 1.0 - q * q;
  return -315.0 / (256.0 * h) * u * u * u * u;
}

// The same for W_spiky, with u = 1 - q: Phi(d) = u^5 (3 - 2u) / 2, dPhi/dd = -(30 / h) (u^4 / 4 - u^5 / 5).
inline double spiky_wall_fraction(double d, double h) {
  if (d >= h) return 0.0;
  const double u = 1.0 - (d > 0.0 ? d / h : 0.0);
  return 0.5 * u * u * u * u * u * (3.0 - 2.0 * u);
}

inline double spiky_wall_slope(double d, double h) {
  if (d >= h) return 0.0;
  const double u = 1.0 - (d > 0.0 ? d / h : 0.0), u4 = u * u * u * u;
  return -30.0 / h * (u4 / 4.0 - u4 * u / 5.0);
}

inline double wall_fraction(DensityKernel k, double d, double h) {
  return k == DensityKernel::Poly6 ? wall_density_fraction(d, h) : spiky_wall_fraction(d, h);
}
inline double wall_slope(DensityKernel k, double d, double h) {
  return k == DensityKernel::Poly6 ? wall_density_slope(d, h) : spiky_wall_slope(d, h);
}

// The box's share of a particle's density, as a fraction of rho_0: 1 - prod over the six walls
// of (1 - beta Phi), exact for a separable kernel and within 1% (edge) / 3% (corner) of the
// lattice sum for poly6. beta = Scene::wall_scale(); k is Scene::density_kernel(). Its gradient, for the pressure force
// a = -(p / rho^2) rho_0 grad(share) that makes the wall term conservative, goes to *grad.
inline double wall_share(DensityKernel k, const glm::dvec3& x, const glm::dvec3& lo, const glm::dvec3& hi, double h,
                         double beta, glm::dvec3* grad) {
  double f[6], df[6];  // (1 - beta Phi) per wall and its derivative along +axis
  double inside = 1.0;
  for (int a = 0; a < 3; ++a) {
    f[2 * a] = 1.0 - beta * wall_fraction(k, x[a] - lo[a], h);
    df[2 * a] = -beta * wall_slope(k, x[a] - lo[a], h);
    f[2 * a + 1] = 1.0 - beta * wall_fraction(k, hi[a] - x[a], h);
    df[2 * a + 1] = beta * wall_slope(k, hi[a] - x[a], h);
    inside *= f[2 * a] * f[2 * a + 1];
  }
  if (grad) {
    for (int a = 0; a < 3; ++a) {
      double others = 1.0;
      for (int w = 0; w < 6; ++w)
        if (w / 2 != a) others *= f[w];
      (*grad)[a] = -others * (df[2 * a] * f[2 * a + 1] + f[2 * a] * df[2 * a + 1]);
    }
  }
  return 1.0 - inside;
}

// W_visc itself, for the normalisation tests.
inline double visc(double len, double h) {
  if (len >= h || len <= 0.0) return 0.0;
  const double q = len / h;
  return 15.0 / (2.0 * std::numbers::pi * h * h * h) * (-q * q * q / 2.0 + q * q + 1.0 / (2.0 * q) - 1.0);
}

}  // namespace fluid::kernels
