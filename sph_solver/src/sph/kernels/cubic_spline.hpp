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

  real w(real q) const { return q < 2 ? w_in(q) : 0; }
  real fac(real q) const { return q < 2 ? fac_in(q) : 0; }
  // Branch-free forms for 0 < q < 2, for the vectorised pair loop (it masks pairs outside the support).
  real w_in(real q) const {
    const real s = 2 - q;
    return q < 1 ? norm * (1 - 1.5f * q * q + 0.75f * q * q * q) : norm * 0.25f * s * s * s;
  }
  real fac_in(real q) const {
    const real c = norm * inv_h * inv_h, s = 2 - q;
    return q < 1 ? c * (-3 + 2.25f * q) : -0.75f * c * s * s / q;
  }
};

}  // namespace sph
