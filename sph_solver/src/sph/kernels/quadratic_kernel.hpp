#pragma once
// Quadratic kernel of Johnson, Stryk & Beissel (1996), 2D: W = 3/(2 pi h^2) (q^2/4 - q + 1), 0 <= q <= 2.
// Its gradient does not vanish at q = 0, which keeps particles from clumping in compression.
#include "sph/core/types.hpp"

namespace sph {

struct QuadraticKernel {
  static constexpr const char* name = "quadratic";
  static constexpr bool tensile_correction = false;
  real h, inv_h, norm;  // norm = 3 / (2 pi h^2)

  explicit QuadraticKernel(real h_) : h(h_), inv_h(1 / h_), norm(3 / (2 * kPi * h_ * h_)) {}

  real w(real q) const { return q < 2 ? norm * (0.25f * q * q - q + 1) : 0; }
  // (1/r) dW/dr, so that grad_i W_ij = r_ij * fac.
  real fac(real q) const { return q < 2 ? fac_in(q) : 0; }
  // Branch-free forms for 0 < q < 2, for the vectorised pair loop (it masks pairs outside the support).
  real w_in(real q) const { return norm * (0.25f * q * q - q + 1); }
  real fac_in(real q) const { return norm * inv_h * inv_h * (0.5f - 1 / q); }
};

}  // namespace sph
