#pragma once
// Artificial viscosity of Monaghan (1992): Pi_ij = -alpha cbar mu_ij / rhobar for approaching pairs,
// mu_ij = h v_ij.r_ij / (r_ij^2 + eta^2), eta^2 = 0.01 h^2. Added to the pressure term of the momentum equation.
#include <algorithm>

#include "sph/physics/pair.hpp"

namespace sph {

struct ArtificialViscosityMonaghan1992 {
  static constexpr const char* name = "artificial";
  static constexpr bool sps = false;
  real alpha, h, eta2;

  void pair(const Pair& p, real& pi_ij, real& /*ax*/, real& /*az*/) const {
    // min(v.r, 0): only approaching pairs, written without a branch so the pair loop vectorises.
    const real mu = h * std::min(p.dvx * p.rx + p.dvz * p.rz, real(0)) / (p.r2 + eta2);
    pi_ij -= alpha * (p.c_i + p.c_j) * mu / (p.rho_i + p.rho_j);
  }
};

}  // namespace sph
