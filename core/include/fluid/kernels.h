// kernels.h - the SPH smoothing kernels of docs/method.md §1 (Müller et al. 2003), in double.
// The shaders implement the same formulas from the same coefficients (SimParams).
#pragma once

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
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

// The cubic spline (Monaghan 1992) with support radius h, q = |r| / h:
//   W_cubic(r, h) = 8 / (pi h^3) (6 q^3 - 6 q^2 + 1) for q <= 1/2, 16 / (pi h^3) (1 - q)^3 for q <= 1, else 0.
// The density kernel of the conservative pressure force (scene.h, PressureForce), whose gradient
// is grad W_cubic. At h = 2 spacings a particle's own W(0) is 32% of its density (spiky's was
// 48%), the lattice sum of V W is 0.99997 and that of the gradient's second moment 1.020 I
// (docs/method.md, "Kernel"), so the seeded liquid has its true mass at rest density.
inline double cubic_coef(double h) { return 8.0 / (std::numbers::pi * h * h * h); }
inline double cubic(double len, double h) {
  const double q = len / h;
  if (q >= 1.0) return 0.0;
  if (q <= 0.5) return cubic_coef(h) * (6.0 * q * q * q - 6.0 * q * q + 1.0);
  const double d = 1.0 - q;
  return cubic_coef(h) * 2.0 * d * d * d;
}

// grad W_cubic(r, h) = 8 / (pi h^4) w'(q) r / |r|, w'(q) = 6 q (3 q - 2) for q <= 1/2,
// -6 (1 - q)^2 for q <= 1; zero at r = 0 and beyond h.
inline glm::dvec3 cubic_grad(const glm::dvec3& r, double h) {
  const double len = glm::length(r);
  if (len >= h || len <= 0.0) return glm::dvec3(0.0);
  const double q = len / h;
  const double dw = q <= 0.5 ? 6.0 * q * (3.0 * q - 2.0) : -6.0 * (1.0 - q) * (1.0 - q);
  return cubic_coef(h) / h * dw * (r / len);
}

// The kernel of the density sum: poly6 with the paper's eq. (11), the cubic spline with the
// conservative pressure force. Takes |r|^2.
enum class DensityKernel { Poly6, Cubic };
inline double density_kernel(DensityKernel k, double r2, double h) {
  return k == DensityKernel::Poly6 ? poly6(r2, h) : cubic(std::sqrt(r2), h);
}

// The gradient the pressure force takes: grad W_spiky with eq. (11) (the paper's), grad W_cubic
// with the conservative force.
inline glm::dvec3 pressure_grad(DensityKernel k, const glm::dvec3& r, double h) {
  return k == DensityKernel::Poly6 ? spiky_grad(r, h) : cubic_grad(r, h);
}

// lap W_visc(r, h) = 45 / (pi h^6) (h - |r|) for |r| <= h, else 0; takes |r|.
inline double visc_lap(double len, double h) {
  if (len >= h) return 0.0;
  return visc_lap_coef(h) * (h - len);
}

// The cohesion kernel of Akinci, Akinci and Teschner 2013 ("Versatile surface tension and
// adhesion for SPH fluids", ACM TOG 32(6)), with support h, q = |r| / h:
//   C(r) = 32 / (pi h^9) ((h - r)^3 r^3) for 2r > h, (2 (h - r)^3 r^3 - h^6 / 64) for 0 < r <= h/2,
// i.e. 32 / (pi h^3) c(q) with c = (1 - q)^3 q^3, or 2 (1 - q)^3 q^3 - 1/64.
inline double cohesion(double len, double h) {
  const double q = len / h;
  if (q >= 1.0 || q <= 0.0) return 0.0;
  const double c = (1.0 - q) * (1.0 - q) * (1.0 - q) * q * q * q;
  return 32.0 / (std::numbers::pi * h * h * h) * (q > 0.5 ? c : 2.0 * c - 1.0 / 64.0);
}

// Their adhesion kernel: A(r) = 0.007 / h^3.25 (-4 r^2 / h + 6 r - 2 h)^(1/4) for h/2 < r <= h,
// else 0; i.e. 0.007 / h^3 (-4 q^2 + 6 q - 2)^(1/4).
inline double adhesion(double len, double h) {
  const double q = len / h;
  if (q >= 1.0 || q <= 0.5) return 0.0;
  return 0.007 / (h * h * h) * std::pow(std::max(-4.0 * q * q + 6.0 * q - 2.0, 0.0), 0.25);
}

// W_visc itself, for the normalisation tests.
inline double visc(double len, double h) {
  if (len >= h || len <= 0.0) return 0.0;
  const double q = len / h;
  return 15.0 / (2.0 * std::numbers::pi * h * h * h) * (-q * q * q / 2.0 + q * q + 1.0 / (2.0 * q) - 1.0);
}

}  // namespace fluid::kernels
