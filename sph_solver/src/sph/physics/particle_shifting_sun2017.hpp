#pragma once
// Particle shifting in the form of the delta+-SPH of Sun, Colagrossi, Marrone, Antuono & Zhang (2017): a
// fluid particle is advected with u + u_s, u_s = -A h U F_i, so that each step moves it by A h U dt away from
// where particles crowd, which keeps the arrangement near-regular where shear disorders it. U is the largest
// fluid speed (theirs: A = 4 with a time step at CFL 1). Inside the fluid F_i = grad C_i + 0.2 G_i: the
// concentration gradient grad C_i = sum_j V_j grad_i W_ij and the anti-clustering sum
// G_i = sum_j V_j (W_ij / W(dp))^4 grad_i W_ij, which weights the nearest neighbours alone.
// Near the free surface grad C is the surface's own concentration jump, not disorder: it pushes the rows under
// the surface up into it (one row under a flat surface at 0.37 |u| for A = 2 with a particle's own |u| for U,
// which raised the piston flume's mean level by 0.3 m). Sun et al. shift such particles only along the
// surface, about a normal that the particle's own grad C tilts as soon as it is displaced (that left the
// flume's decay as it was); here a particle in the surface band is shifted by 0.2 G alone, which on that row
// does not see the missing water (2 dp away and more), and one on the surface is not shifted. The position
// divergence div r_i = -sum_j V_j r_ij . grad_i W_ij tells them apart: in 2D it is 2 inside the fluid, 1.98
// two rows under a flat surface, 1.73 one row under it, 1.21 on it (Wendland C2, h = 1.7 dp). Walls'
// particles count in every sum, so that a wall reads as fluid. No scene uses it: in the piston flume it halved
// the wave's decay but sent out a free second harmonic and lowered the mean level (README, wave damping).
#include "sph/core/types.hpp"

namespace sph {

struct ParticleShiftingSun2017 {
  static constexpr real surface_divergence = 1.5f;  // div r below it: on the free surface
  static constexpr real band_divergence = 1.95f;    // ... below this: in the surface band
  real a_h_u = 0;                                    // A h U (m^2/s)
  real inv_w_dp = 0;                                 // 1 / W(dp)

  struct Sums {
    real cx = 0, cz = 0, gx = 0, gz = 0, div = 0;  // grad C, G, div r
  };
  // One neighbour's share of the sums: its volume, W_ij, grad_i W_ij = fac r_ij and fac r_ij^2 (scalars, not
  // Sums, for the pair loop's SIMD reduction).
  void pair(real volume, real w, real gx, real gz, real fac_r2, real& cx, real& cz, real& ax, real& az,
            real& div) const {
    const real q = w * inv_w_dp, q2 = q * q, vg = volume * q2 * q2;
    cx += volume * gx;
    cz += volume * gz;
    ax += vg * gx;
    az += vg * gz;
    div -= volume * fac_r2;
  }
  // The shifting velocity u_s of particle i from its sums.
  void velocity(const Sums& s, real& usx, real& usz) const {
    const real k = s.div < surface_divergence ? real(0) : -a_h_u;
    const real c = s.div < band_divergence ? real(0) : real(1);
    usx = k * (c * s.cx + 0.2f * s.gx);
    usz = k * (c * s.cz + 0.2f * s.gz);
  }
};

}  // namespace sph
