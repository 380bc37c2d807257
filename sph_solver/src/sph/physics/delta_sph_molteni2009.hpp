#pragma once
// Density diffusion of Molteni & Colagrossi (2009), the delta-SPH term:
//   drho_i/dt += delta h c0 sum_j 2 (rho_j - rho_i) (r_ji . grad_i W_ij) / (r_ij^2 + eta^2) m_j/rho_j.
// Applied between fluid particles only.
#include "sph/physics/pair.hpp"

namespace sph {

struct DeltaSphMolteni2009 {
  static constexpr const char* name = "molteni2009";
  static constexpr bool active = true;
  real delta_h_c0, eta2;

  real pair(const Pair& p) const {
    return delta_h_c0 * 2 * (p.rho_j - p.rho_i) * (-p.r2 * p.fac) / (p.r2 + eta2) * p.m_j / p.rho_j;
  }
};

struct NoDensityDiffusion {
  static constexpr const char* name = "none";
  static constexpr bool active = false;
  real pair(const Pair&) const { return 0; }
};

}  // namespace sph
