#pragma once
// Kernel gradient correction of Bonet & Lok (1999) for the pressure gradient: each particle's pressure acts
// through its own corrected gradient,
//   (P_i/rho_i^2 + P_j/rho_j^2) grad_i W_ij  ->  (P_i/rho_i^2 B_i + P_j/rho_j^2 B_j) grad_i W_ij,
//   B_i = M_i^-1,   M_i = sum_j V_j r_ji (x) grad_i W_ij,
// over the neighbours the momentum sum sees (fluid and boundary, V_j = m_j/rho_j). With B = M^-1 the
// gradient of a linear field is exact on any particle arrangement; the plain SPH gradient is not, and its
// error (spurious vorticity, Colagrossi et al. 2013) is what damps a standing or travelling wave: measured
// here on a sloshing tank (README, wave damping) at about 6 % of the amplitude per period with laminar or
// laminar + SPS viscosity, Verlet or symplectic, any delta. The pair force stays antisymmetric, so momentum
// is conserved (artificial viscosity's Pi_ij, symmetric, is left uncorrected for that). The first form, the
// plain sum under (B_i + B_j)/2, has cross terms P_i B_j: with it still water did not calm, its kinetic
// energy grew again after 40 s (README).
// Where the support is cut (the free surface, a splash) M is near singular and M^-1 unbounded: B is blended
// towards the identity by d = det M (the weighting of SPHinXsys' weighted kernel gradient correction),
//   B = (d^2 M^-1 + a I) / (d^2 + a),  a = 0.3,
// so that a full support gets nearly the whole correction and a particle alone none. Boundary particles keep
// the identity.
#include <cmath>
#include <vector>

#include "sph/core/cell_grid.hpp"
#include "sph/core/particles.hpp"
#include "sph/physics/pair.hpp"

namespace sph {

struct KernelGradientCorrectionBonetLok1999 {
  static constexpr real blend = 0.3f;

  struct Matrix { real xx, xz, zz; };

  // B from the symmetric M.
  static Matrix correction(real mxx, real mxz, real mzz) {
    const real det = mxx * mzz - mxz * mxz;
    const real d2 = det > 0 ? det * det : real(0);
    const real w = d2 / (d2 + blend);        // share of M^-1
    const real inv = det > 0 ? 1 / det : real(0);
    const real one = (1 - w);                 // share of the identity
    return {w * mzz * inv + one, -w * mxz * inv, w * mxx * inv + one};
  }

  // B of every particle, in cell order (identity for boundary particles). xs, zs: positions relative to the
  // grid origin, as the pair pass reads them; sees(j, rx, rz): whether j acts on i in the momentum sum.
  template <class K, class Sees>
  static void matrices(const K& kernel, const CellGrid& grid, const ParticleStore& p, const real* xs, const real* zs,
                       const real* fluid, Sees sees, std::vector<real>& bxx, std::vector<real>& bxz,
                       std::vector<real>& bzz) {
    const std::size_t n = p.size();
    bxx.assign(n, 1);
    bxz.assign(n, 0);
    bzz.assign(n, 1);
    const real h = kernel.h, supp2 = 4 * h * h, tiny = 1e-12f * h * h;
    // V_j = m_j / rho_j once per particle, not per pair
    std::vector<real> volume(n);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) volume[i] = p.mass[i] / p.rho[i];
    const real* __restrict vol = volume.data();
    const int cx0 = grid.column_begin(), cx1 = grid.column_end(), ncz = grid.ncz();
#pragma omp parallel for schedule(dynamic, 4) firstprivate(sees)
    for (int cx = cx0; cx < cx1; ++cx)
      for (int cz = 0; cz < ncz; ++cz) {
        CellRange nb[3];
        const int nr = grid.neighbour_ranges(cx, cz, nb);
        for (std::uint32_t i = grid.cell_begin(cx, cz); i < grid.cell_end(cx, cz); ++i) {
          if (!fluid[i]) continue;
          const real xi = xs[i], zi = zs[i];
          real mxx = 0, mxz = 0, mzz = 0;
          for (int r = 0; r < nr; ++r) {
#pragma omp simd reduction(+ : mxx, mxz, mzz)
            for (std::size_t j = nb[r].begin; j < nb[r].end; ++j) {
              const real rx = xi - xs[j], rz = zi - zs[j];
              const real r2 = squared_distance(rx, rz, tiny);
              const real in = (r2 < supp2 && r2 > tiny && sees(j, rx, rz)) ? vol[j] : real(0);
              const real vf = in * kernel.fac_in(std::sqrt(r2) * kernel.inv_h);
              // r_ji (x) grad_i W_ij = -r_ij (x) r_ij fac: symmetric.
              mxx -= vf * rx * rx; mxz -= vf * rx * rz; mzz -= vf * rz * rz;
            }
          }
          const Matrix b = correction(mxx, mxz, mzz);
          bxx[i] = b.xx; bxz[i] = b.xz; bzz[i] = b.zz;
        }
      }
  }
};

}  // namespace sph
