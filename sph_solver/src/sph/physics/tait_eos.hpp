#pragma once
// Tait equation of state (Batchelor 1967; Monaghan 1994): P = B [(rho/rho0)^gamma - 1], B = c0^2 rho0 / gamma.
#include <cmath>

#include "sph/core/types.hpp"

namespace sph {

struct TaitEOS {
  real rho0 = 1000, c0 = 0, gamma = 7, B = 0;

  TaitEOS() = default;
  TaitEOS(real rho0_, real c0_, real gamma_) : rho0(rho0_), c0(c0_), gamma(gamma_), B(c0_ * c0_ * rho0_ / gamma_) {}

  real pressure(real rho) const {
    const real r = rho / rho0;
    if (gamma == 7) {  // the usual exponent: a few multiplications instead of pow in the per-particle pass
      const real r2 = r * r, r3 = r2 * r;
      return B * (r3 * r3 * r - 1);
    }
    return B * (std::pow(r, gamma) - 1);
  }
  real density(real p) const { return rho0 * std::pow(p / B + 1, 1 / gamma); }
  // Elastic energy per unit mass stored by compressing from rho0 to rho: e = integral of P/rho'^2 drho'
  // = B [(rho^(gamma-1) - rho0^(gamma-1)) / ((gamma-1) rho0^gamma) + 1/rho - 1/rho0] (J/kg).
  double specific_energy(double rho) const {
    const double g = gamma, r0 = rho0;
    return B * ((std::pow(rho, g - 1) - std::pow(r0, g - 1)) / ((g - 1) * std::pow(r0, g)) + 1 / rho - 1 / r0);
  }
  // Sound speed c = c0 (rho/rho0)^((gamma-1)/2).
  real sound_speed(real rho) const {
    const real r = rho / rho0;
    if (gamma == 7) return c0 * r * r * r;
    return c0 * std::pow(r, (gamma - 1) / 2);
  }
};

}  // namespace sph
