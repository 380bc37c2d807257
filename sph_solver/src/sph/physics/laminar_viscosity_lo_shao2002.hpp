#pragma once
// Laminar viscous stress of Lo & Shao (2002) (Morris et al. 1997 form):
//   dv_i/dt += sum_j m_j 4 nu0 (r_ij . grad_i W_ij) / ((rho_i + rho_j)(r_ij^2 + eta^2)) v_ij.
#include "sph/physics/pair.hpp"

namespace sph {

struct LaminarViscosityLoShao2002 {
  static constexpr const char* name = "laminar";
  static constexpr bool sps = false;
  real nu0, eta2;

  void pair(const Pair& p, real& /*pi_ij*/, real& ax, real& az) const {
    const real k = p.m_j * 4 * nu0 * (p.r2 * p.fac) / ((p.rho_i + p.rho_j) * (p.r2 + eta2));
    ax += k * p.dvx;
    az += k * p.dvz;
  }
};

}  // namespace sph
