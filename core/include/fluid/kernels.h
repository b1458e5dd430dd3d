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

// lap W_visc(r, h) = 45 / (pi h^6) (h - |r|) for |r| <= h, else 0; takes |r|.
inline double visc_lap(double len, double h) {
  if (len >= h) return 0.0;
  return visc_lap_coef(h) * (h - len);
}

// W_visc itself, for the normalisation tests.
inline double visc(double len, double h) {
  if (len >= h || len <= 0.0) return 0.0;
  const double q = len / h;
  return 15.0 / (2.0 * std::numbers::pi * h * h * h) *
         (-q * q * q / 2.0 + q * q + 1.0 / (2.0 * q) - 1.0);
}

}  // namespace fluid::kernels
