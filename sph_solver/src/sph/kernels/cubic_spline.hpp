#pragma once
// Cubic B-spline kernel (Monaghan & Lattanzio 1985), 2D, with Monaghan's (2000) tensile correction
// R f^n, f = W(r)/W(dp), n = 4, against the pairing instability it suffers under tension.
#include "sph/core/types.hpp"

namespace sph {

struct CubicSpline {
  static constexpr const char* name = "cubic_spline";
  static constexpr bool tensile_correction = true;
  real h, inv_h, norm;  // norm = 10 / (7 pi h^2)

  explicit CubicSpline(real h_) : h(h_), inv_h(1 / h_), norm(10 / (7 * kPi * h_ * h_)) {}

  real w(real q) const {
    if (q < 1) return norm * (1 - 1.5f * q * q + 0.75f * q * q * q);
    if (q < 2) { const real s = 2 - q; return norm * 0.25f * s * s * s; }
    return 0;
  }
  real fac(real q) const {
    const real c = norm * inv_h * inv_h;
    if (q < 1) return c * (-3 + 2.25f * q);
    if (q < 2) { const real s = 2 - q; return -0.75f * c * s * s / q; }
    return 0;
  }
};

}  // namespace sph
