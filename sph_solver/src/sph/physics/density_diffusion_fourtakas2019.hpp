#pragma once
// Density diffusion of Fourtakas, Dominguez, Vacondio & Rogers (2019): the delta-SPH term with the
// hydrostatic part of the density difference removed, so that it does not drive particles in still water:
//   (rho_j - rho_i) -> (rho_j - rho_i) - rho^H_ji,   rho^H_ji = rho0 [(1 + (P^H_j - P^H_i)/B)^(1/gamma) - 1],
//   P^H_j - P^H_i = -rho0 g . r_ij (r_ij = x_i - x_j). The power is replaced by its second-order expansion in x = dP/B,
//   exact to ~x^3 (x < 1e-3 across one kernel support at any c0 >= 10 sqrt(g h)).
#include "sph/physics/pair.hpp"

namespace sph {

struct DensityDiffusionFourtakas2019 {
  static constexpr const char* name = "fourtakas2019";
  static constexpr bool active = true;
  real delta_h_c0, eta2;
  real rho0, gamma;
  real gx_over_b, gz_over_b;  // rho0 g / B, so that x = -(rho0/B) g . r_ij

  real pair(const Pair& p) const {
    const real x = -(gx_over_b * p.rx + gz_over_b * p.rz);  // (P^H_j - P^H_i)/B; r_ij = x_i - x_j
    const real rho_h = rho0 * (x / gamma) * (1 - (gamma - 1) * x / (2 * gamma));
    return delta_h_c0 * 2 * ((p.rho_j - p.rho_i) - rho_h) * (-p.r2 * p.fac) / (p.r2 + eta2) * p.m_j / p.rho_j;
  }
};

}  // namespace sph
