#pragma once
// delta-SPH of Antuono, Colagrossi, Marrone & Molteni (2010), the density diffusion with the renormalised
// density gradient:
//   drho_i/dt += delta h c0 sum_j psi_ij . grad_i W_ij m_j/rho_j,
//   psi_ij = 2 (rho_j - rho_i) r_ji / |r_ji|^2 - (<grad rho>^L_i + <grad rho>^L_j),
//   <grad rho>^L_i = L_i sum_j (rho_j - rho_i) grad_i W_ij m_j/rho_j,  L_i = [sum_j r_ji (x) grad_i W_ij m_j/rho_j]^-1.
// The renormalised gradient is exact for a linear density field even where the kernel is cut by the free
// surface, so the term vanishes pair by pair on the hydrostatic field and on the locally linear field of a
// long wave (kh << 1 over a support): it diffuses the density noise, not the wave's density field. (Wave
// height is then the kernel's matter: README, piston flume — the quadratic kernel at h = 1.3 dp lost about
// 40 % of H per wavelength with this term as with the others, Wendland C2 at h = 1.7 dp kept it.)
// As grad_i W_ij is parallel to r_ij, psi_ij . grad_i W_ij = 2 (rho_j - rho_i - rho^L_ij) r_ji . grad_i W_ij / r^2
// with rho^L_ij = (<grad rho>_i + <grad rho>_j) . r_ji / 2: Molteni's form, the linear part removed.
// Fluid neighbours only, as the other density terms.
#include <cmath>
#include <vector>

#include "sph/core/cell_grid.hpp"
#include "sph/core/particles.hpp"
#include "sph/physics/pair.hpp"

namespace sph {

struct DeltaSphAntuono2010 {
  static constexpr const char* name = "antuono2010";
  static constexpr bool active = true;
  static constexpr bool renormalised_gradient = true;
  real delta_h_c0, eta2;

  // gsx, gsz: <grad rho>^L_i + <grad rho>^L_j.
  real pair(const Pair& p, real gsx, real gsz) const {
    const real rho_l = -0.5f * (gsx * p.rx + gsz * p.rz);  // r_ji = -r_ij
    return delta_h_c0 * 2 * ((p.rho_j - p.rho_i) - rho_l) * (-p.r2 * p.fac) / (p.r2 + eta2) * p.m_j / p.rho_j;
  }

  // <grad rho>^L of every fluid particle (zero for boundary particles and where L is singular: a particle
  // with too few neighbours to span the plane, where the term falls back to Molteni's). xs, zs: positions
  // relative to the grid origin, as the pair pass reads them.
  template <class K>
  static void gradient(const K& kernel, const CellGrid& grid, const ParticleStore& p, const real* xs, const real* zs,
                       const real* fluid, std::vector<real>& volume, std::vector<real>& gx_out,
                       std::vector<real>& gz_out) {
    const std::size_t n = p.size();
    gx_out.assign(n, 0);
    gz_out.assign(n, 0);
    volume.resize(n);
    const real* __restrict rho = p.rho.data();
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) volume[i] = fluid[i] * p.mass[i] / rho[i];  // 0 for boundary particles
    const real h = kernel.h, supp2 = 4 * h * h, tiny = 1e-12f * h * h;
    const real* __restrict vol = volume.data();
    const int cx0 = grid.column_begin(), cx1 = grid.column_end(), ncz = grid.ncz();
#pragma omp parallel for schedule(dynamic, 4)
    for (int cx = cx0; cx < cx1; ++cx)
      for (int cz = 0; cz < ncz; ++cz) {
        CellRange nb[3];
        const int nr = grid.neighbour_ranges(cx, cz, nb);
        for (std::uint32_t i = grid.cell_begin(cx, cz); i < grid.cell_end(cx, cz); ++i) {
          if (!fluid[i]) continue;
          const real xi = xs[i], zi = zs[i], rhoi = rho[i];
          real mxx = 0, mxz = 0, mzz = 0, bx = 0, bz = 0;
          for (int r = 0; r < nr; ++r) {
#pragma omp simd reduction(+ : mxx, mxz, mzz, bx, bz)
            for (std::size_t j = nb[r].begin; j < nb[r].end; ++j) {
              const real rx = xi - xs[j], rz = zi - zs[j];
              const real r2 = squared_distance(rx, rz, tiny);
              const real in = (r2 < supp2 && r2 > tiny) ? vol[j] : real(0);
              const real vf = in * kernel.fac_in(std::sqrt(r2) * kernel.inv_h);
              // r_ji (x) grad_i W_ij = -r_ij (x) r_ij fac: symmetric.
              mxx -= vf * rx * rx; mxz -= vf * rx * rz; mzz -= vf * rz * rz;
              bx += vf * (rho[j] - rhoi) * rx;
              bz += vf * (rho[j] - rhoi) * rz;
            }
          }
          const real det = mxx * mzz - mxz * mxz;
          // In the bulk L ~ identity (det ~ 1); a particle on a line of neighbours or alone has det ~ 0.
          if (!(det > 1e-3f)) continue;
          gx_out[i] = (mzz * bx - mxz * bz) / det;
          gz_out[i] = (mxx * bz - mxz * bx) / det;
        }
      }
  }
};

}  // namespace sph
