// Kernel normalisation and gradient, checked against numerical integration and finite differences.
#include <gtest/gtest.h>

#include <cmath>

#include "sph/kernels/kernels.hpp"

using namespace sph;

namespace {

template <class K>
double integral_2d(const K& k) {
  // Integral of W over the plane in polar coordinates: 2 pi int_0^{2h} W(r) r dr (midpoint rule, double).
  const int n = 200000;
  const double rmax = 2 * k.h, dr = rmax / n;
  double s = 0;
  for (int i = 0; i < n; ++i) {
    const double r = (i + 0.5) * dr;
    s += k.w(static_cast<real>(r / k.h)) * r * dr;
  }
  return 2 * M_PI * s;
}

template <class K>
void check_kernel(const K& k) {
  SCOPED_TRACE(K::name);
  EXPECT_NEAR(integral_2d(k), 1.0, 2e-5);
  EXPECT_EQ(k.w(2.0f), 0.0f);
  EXPECT_EQ(k.w(2.5f), 0.0f);
  EXPECT_EQ(k.fac(2.0f), 0.0f);
  EXPECT_GT(k.w(0.0f), k.w(1.0f));
  // (1/r) dW/dr against a central difference of W(r).
  for (double q : {0.1, 0.4, 0.8, 0.99, 1.01, 1.3, 1.7, 1.95}) {
    const double r = q * k.h, e = 1e-3 * k.h;
    const double dwdr = (k.w(static_cast<real>((r + e) / k.h)) - k.w(static_cast<real>((r - e) / k.h))) / (2 * e);
    EXPECT_NEAR(k.fac(static_cast<real>(q)) * r, dwdr, 2e-3 * std::abs(k.w(0.0f)) / k.h) << "q = " << q;
    EXPECT_LT(k.fac(static_cast<real>(q)), 0.0f) << "W must decrease with r, q = " << q;
  }
}

}  // namespace

TEST(Kernels, QuadraticNormalisedWithConsistentGradient) { check_kernel(QuadraticKernel(0.013f)); }
TEST(Kernels, WendlandC2NormalisedWithConsistentGradient) { check_kernel(WendlandC2(0.5f)); }
TEST(Kernels, CubicSplineNormalisedWithConsistentGradient) { check_kernel(CubicSpline(2.0f)); }

TEST(Kernels, QuadraticMatchesPublishedForm) {
  // Johnson et al. (1996): W = 3/(2 pi h^2) (q^2/4 - q + 1).
  const real h = 0.1f;
  const QuadraticKernel k(h);
  for (real q : {0.0f, 0.5f, 1.0f, 1.5f}) EXPECT_NEAR(k.w(q), 3 / (2 * M_PI * h * h) * (q * q / 4 - q + 1), 1e-3);
}

TEST(Kernels, LatticeSumIsNearUnity) {
  // On a square lattice of spacing dp the kernel sum (times dp^2) is the discrete normalisation.
  const real dp = 0.01f;
  with_kernel(KernelKind::WendlandC2, 1.5f * dp, [&](auto k) {
    double s = 0;
    for (int i = -5; i <= 5; ++i)
      for (int j = -5; j <= 5; ++j) s += k.w(static_cast<real>(std::hypot(i * dp, j * dp) / k.h)) * dp * dp;
    EXPECT_NEAR(s, 1.0, 0.01);
    return 0;
  });
}
