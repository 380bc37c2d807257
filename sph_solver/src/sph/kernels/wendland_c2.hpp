#pragma once
// Wendland (1995) C2 kernel, 2D: W = 7/(4 pi h^2) (1 - q/2)^4 (2q + 1), 0 <= q <= 2.
#include "sph/core/types.hpp"

namespace sph {

struct WendlandC2 {
  static constexpr const char* name = "wendland_c2";
  static constexpr bool tensile_correction = false;
  real h, inv_h, norm;  // norm = 7 / (4 pi h^2)

  explicit WendlandC2(real h_) : h(h_), inv_h(1 / h_), norm(7 / (4 * kPi * h_ * h_)) {}

  real w(real q) const { return q < 2 ? w_in(q) : 0; }
  real fac(real q) const { return q < 2 ? fac_in(q) : 0; }
  // Branch-free forms for 0 < q < 2, for the vectorised pair loop (it masks pairs outside the support).
  real w_in(real q) const {
    const real s = 1 - 0.5f * q;
    return norm * s * s * s * s * (2 * q + 1);
  }
  real fac_in(real q) const {
    const real s = 1 - 0.5f * q;
    return -5 * norm * inv_h * inv_h * s * s * s;
  }
};

}  // namespace sph
