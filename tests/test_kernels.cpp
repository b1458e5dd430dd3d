// The smoothing kernels of METHOD.md §1: normalisation, symmetry, support.
#include "fluid/kernels.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace fluid;

namespace {

// sum over a cubic lattice of spacing s of s^3 W(|r|): the discrete normalisation, ~ 1.
template <class W>
double lattice_sum(double s, double h, W&& w) {
  const int n = static_cast<int>(std::ceil(h / s)) + 1;
  double sum = 0.0;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) sum += s * s * s * w(s * std::sqrt(double(i * i + j * j + k * k)));
  return sum;
}

// 4 pi int_0^h W(r) r^2 dr by the midpoint rule: the continuous normalisation, = 1.
template <class W>
double radial_integral(double h, W&& w) {
  const int n = 200000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double r = (i + 0.5) * h / n;
    sum += w(r) * r * r;
  }
  return 4.0 * std::numbers::pi * sum * h / n;
}

}  // namespace

TEST_CASE("poly6 and viscosity kernels integrate to one", "[kernels]") {
  for (double h : {0.01, 0.04, 1.0}) {
    CHECK(radial_integral(h, [&](double r) { return kernels::poly6(r * r, h); }) == Approx(1.0).epsilon(1e-6));
    CHECK(radial_integral(h, [&](double r) { return kernels::spiky(r, h); }) == Approx(1.0).epsilon(1e-6));
    CHECK(radial_integral(h, [&](double r) { return kernels::visc(r, h); }) == Approx(1.0).epsilon(1e-4));
  }
}

TEST_CASE("sum of m W / rho over a lattice is close to one", "[kernels]") {
  // With m = rho_0 s^3, sum_j m W / rho_0 = sum_j s^3 W. A lattice is not the continuum: the
  // error is 1.0% at h = 2 s (the default smoothing ratio) and 0.2% at h = 3 s.
  const double s = 0.02;
  CHECK(lattice_sum(s, 2.0 * s, [&](double r) { return kernels::poly6(r * r, 2.0 * s); }) ==
        Approx(1.0).epsilon(0.011));
  CHECK(lattice_sum(s, 3.0 * s, [&](double r) { return kernels::poly6(r * r, 3.0 * s); }) ==
        Approx(1.0).epsilon(0.003));
}

TEST_CASE("spiky gradient is antisymmetric and points from j to i", "[kernels]") {
  const double h = 0.04;
  for (const glm::dvec3 r :
       {glm::dvec3(0.01, 0.0, 0.0), glm::dvec3(0.003, -0.02, 0.011), glm::dvec3(-0.02, 0.02, 0.02)}) {
    const glm::dvec3 g = kernels::spiky_grad(r, h), gm = kernels::spiky_grad(-r, h);
    CHECK(glm::length(g + gm) <= 1e-12 * glm::length(g));
    // W decreases with distance, so grad W points from i back towards j: opposite to r.
    CHECK(glm::dot(g, r) < 0.0);
    // Magnitude 45 / (pi h^6) (h - |r|)^2.
    const double len = glm::length(r);
    CHECK(glm::length(g) == Approx(45.0 / (std::numbers::pi * std::pow(h, 6)) * (h - len) * (h - len)));
  }
  CHECK(glm::length(kernels::spiky_grad(glm::dvec3(0.0), h)) == 0.0);
}

TEST_CASE("kernels are zero at and beyond h", "[kernels]") {
  const double h = 0.04;
  for (double r : {h, h * 1.0000001, 1.5 * h, 10.0 * h}) {
    CHECK(kernels::poly6(r * r, h) == 0.0);
    CHECK(glm::length(kernels::spiky_grad(glm::dvec3(r, 0.0, 0.0), h)) == 0.0);
    CHECK(kernels::visc_lap(r, h) == 0.0);
    CHECK(kernels::visc(r, h) == 0.0);
  }
  // And positive just inside.
  CHECK(kernels::poly6(0.999 * h * 0.999 * h, h) > 0.0);
  CHECK(kernels::visc_lap(0.999 * h, h) > 0.0);
}

TEST_CASE("the walls' density share: zero beyond h, Phi at a face, a consistent gradient", "[kernels][walls]") {
  const double h = 0.04, beta = 0.9;
  const glm::dvec3 lo(0.0), hi(1.0, 0.5, 0.3);
  for (const kernels::DensityKernel k : {kernels::DensityKernel::Poly6, kernels::DensityKernel::Spiky}) {
    INFO((k == kernels::DensityKernel::Poly6 ? "poly6" : "spiky"));
    glm::dvec3 grad;
    CHECK(kernels::wall_share(k, {0.5, 0.25, 0.15}, lo, hi, h, beta, &grad) == 0.0);
    CHECK(glm::length(grad) == 0.0);
    // Half the kernel's support lies beyond a wall for a particle on it.
    CHECK(kernels::wall_fraction(k, 0.0, h) == Approx(0.5));
    CHECK(kernels::wall_fraction(k, h, h) == 0.0);
    // Near one face only: beta Phi(d), with Phi the half-space integral, by quadrature: slabs at z
    // in [d, h], each the disc integral of W over rho in [z, h] (2 pi rho d rho).
    const double d = 0.013;
    const double phi = kernels::wall_fraction(k, d, h);
    double quad = 0.0;
    const int n = 2000;
    for (int i = 0; i < n; ++i) {
      const double z = d + (i + 0.5) * (h - d) / n;
      double disc = 0.0;
      for (int m = 0; m < n; ++m) {
        const double rho = z + (m + 0.5) * (h - z) / n;
        disc += 2.0 * std::numbers::pi * rho * kernels::density_kernel(k, rho * rho, h) * (h - z) / n;
      }
      quad += disc * (h - d) / n;
    }
    CHECK(phi == Approx(quad).epsilon(1e-5));
    CHECK(kernels::wall_share(k, {0.5, d, 0.15}, lo, hi, h, beta, nullptr) == Approx(beta * phi));
    // The slope is Phi's derivative.
    CHECK(
        kernels::wall_slope(k, d, h) ==
        Approx((kernels::wall_fraction(k, d + 1e-7, h) - kernels::wall_fraction(k, d - 1e-7, h)) / 2e-7).epsilon(1e-6));
    // The gradient is the derivative of the share, at a corner where three walls overlap.
    const glm::dvec3 x(0.011, 0.017, 0.29);
    kernels::wall_share(k, x, lo, hi, h, beta, &grad);
    for (int a = 0; a < 3; ++a) {
      glm::dvec3 e(0.0);
      e[a] = 1e-7;
      const double fd = (kernels::wall_share(k, x + e, lo, hi, h, beta, nullptr) -
                         kernels::wall_share(k, x - e, lo, hi, h, beta, nullptr)) /
                        2e-7;
      CHECK(grad[a] == Approx(fd).epsilon(1e-5));
    }
    CHECK(grad.x < 0.0);  // the share grows towards the wall at x = 0
    CHECK(grad.z > 0.0);  // and towards the wall at z = 0.3
  }
}
