#pragma once
// Laminar viscosity plus the Sub-Particle Scale turbulence closure of Gotoh et al. (2001) in the
// weakly-compressible form of Dalrymple & Rogers (2006):
//   dv_i/dt += sum_j m_j (tau_i/rho_i^2 + tau_j/rho_j^2) . grad_i W_ij,
//   tau/rho = 2 nu_t (S - tr(S)/3 I) - 2/3 C_I Delta^2 |S|^2 I,  nu_t = (Cs Delta)^2 |S|,  |S| = sqrt(2 S:S).
// As in SPHysics, tau is built from the velocity gradient of the previous force evaluation.
#include <cmath>

#include "sph/physics/laminar_viscosity_lo_shao2002.hpp"

namespace sph {

struct SpsDalrympleRogers2006 {
  static constexpr const char* name = "laminar_sps";
  static constexpr bool sps = true;
  LaminarViscosityLoShao2002 laminar;
  real cs = 0.12f, ci = 0.0066f, delta = 0;  // delta: the filter width, dp

  void pair(const Pair& p, real& pi_ij, real& ax, real& az) const { laminar.pair(p, pi_ij, ax, az); }

  struct Stress { real xx, xz, zz; };
  // Stress tau (not tau/rho) of a particle from its velocity gradient.
  Stress stress(real rho, real dudx, real dudz, real dwdx, real dwdz) const {
    const real sxx = dudx, szz = dwdz, sxz = 0.5f * (dudz + dwdx);
    const real s2 = 2 * (sxx * sxx + szz * szz + 2 * sxz * sxz);
    const real nut = (cs * delta) * (cs * delta) * std::sqrt(s2);
    const real div3 = (sxx + szz) / 3;
    const real iso = (2.0f / 3) * ci * delta * delta * s2;
    return {rho * (2 * nut * (sxx - div3) - iso), rho * 2 * nut * sxz, rho * (2 * nut * (szz - div3) - iso)};
  }
};

}  // namespace sph
