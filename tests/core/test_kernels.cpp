// The smoothing kernels of docs/method.md §1: normalisation, symmetry, support.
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

TEST_CASE("poly6, cubic and viscosity kernels integrate to one", "[kernels]") {
  for (double h : {0.01, 0.04, 1.0}) {
    CHECK(radial_integral(h, [&](double r) { return kernels::poly6(r * r, h); }) == Approx(1.0).epsilon(1e-6));
    CHECK(radial_integral(h, [&](double r) { return kernels::cubic(r, h); }) == Approx(1.0).epsilon(1e-6));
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

TEST_CASE("cubic spline: continuous, its gradient W's derivative, the lattice's true mass", "[kernels]") {
  const double h = 0.04, s = 0.02;
  // Continuous at q = 1/2 (both branches give 1/4 of W(0)) and zero from h on.
  CHECK(kernels::cubic(0.5 * h * (1 - 1e-12), h) == Approx(kernels::cubic(0.5 * h * (1 + 1e-12), h)));
  CHECK(kernels::cubic(0.5 * h, h) == Approx(0.25 * kernels::cubic(0.0, h)));
  CHECK(kernels::cubic(h, h) == 0.0);
  for (const glm::dvec3 r :
       {glm::dvec3(0.004, 0.0, 0.0), glm::dvec3(0.003, -0.01, 0.011), glm::dvec3(0.02, 0.02, 0.0)}) {
    const glm::dvec3 g = kernels::cubic_grad(r, h);
    CHECK(glm::length(g + kernels::cubic_grad(-r, h)) <= 1e-12 * glm::length(g));
    CHECK(glm::dot(g, r) < 0.0);
    for (int a = 0; a < 3; ++a) {
      glm::dvec3 e(0.0);
      e[a] = 1e-8;
      const double fd = (kernels::cubic(glm::length(r + e), h) - kernels::cubic(glm::length(r - e), h)) / 2e-8;
      CHECK(g[a] == Approx(fd).epsilon(1e-5).margin(1e-3));
    }
  }
  // At h = 2 spacings: sum_j s^3 W = 1 within 3e-5 (m = rho_0 s^3 is the liquid's true mass), a
  // particle's own share s^3 W(0) is 1/pi, and the discrete gradient -sum_j s^3 (x_ij)_x (grad W)_x,
  // which is 1 in the continuum, is 1.020.
  double sum = 0.0, moment = 0.0;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      for (int k = -2; k <= 2; ++k) {
        const glm::dvec3 r = s * glm::dvec3(i, j, k);
        sum += s * s * s * kernels::cubic(glm::length(r), h);
        moment -= s * s * s * r.x * kernels::cubic_grad(r, h).x;
      }
  CHECK(sum == Approx(1.0).epsilon(3e-5));
  CHECK(s * s * s * kernels::cubic(0.0, h) == Approx(1.0 / std::numbers::pi));
  CHECK(moment == Approx(1.020).epsilon(1e-3));
}
