#include "sph/boundaries/wall_pressure_adami2012.hpp"

#include <algorithm>
#include <cmath>

namespace sph {

void wall_pressure_adami2012(const PhysicsOptions& opt, const CellGrid& grid, ParticleStore& p,
                             const std::vector<Vec2>& body_accel, PairScratch& s) {
  with_kernel(opt.kernel, opt.h, [&](auto kernel) {
    const std::size_t n = p.size();
    std::vector<real>& rho_own = s.wall_rho;
    std::vector<real>& rho_other = s.wall_rho_other;
    rho_own.assign(p.rho.begin(), p.rho.end());
    rho_other.assign(p.rho.begin(), p.rho.end());
    const real supp2 = 4 * opt.h * opt.h;
    const real rho0 = opt.eos.rho0;
    // p_w of eq. 27 from the sums over one side's fluid; rho0 where that side has none in reach
    const auto density = [&](real sum_w, real sum_p, real sum_rho_r) {
      return sum_w > 0 ? opt.eos.density(std::max<real>(0, (sum_p + sum_rho_r) / sum_w)) : rho0;
    };
#pragma omp parallel for schedule(dynamic, 4)
    for (int cx = 0; cx < grid.ncx(); ++cx)
      for (int cz = 0; cz < grid.ncz(); ++cz) {
        CellRange nb[3];
        const int nr = grid.neighbour_ranges(cx, cz, nb);
        for (std::uint32_t w = grid.cell_begin(cx, cz); w < grid.cell_end(cx, cz); ++w) {
          if (p.kind[w] == Kind::Fluid) continue;
          real nx, nz, off;
          side_plane(p.side[w], p.side_offset[w], nx, nz, off);
          const Vec2 a = p.kind[w] == Kind::Moving ? body_accel[p.body[w]] : Vec2{};
          const real gx = opt.gx - a.x, gz = opt.gz - a.z;
          real sum[2][3] = {};  // [own side, other side][W, p W, rho (g - a).r W]
          for (int r = 0; r < nr; ++r)
            for (std::uint32_t f = nb[r].begin; f < nb[r].end; ++f) {
              if (p.kind[f] != Kind::Fluid) continue;
              const real rx = static_cast<real>(p.x[w] - p.x[f]), rz = static_cast<real>(p.z[w] - p.z[f]);
              const real r2 = rx * rx + rz * rz;
              if (r2 >= supp2) continue;
              const real wk = kernel.w(std::sqrt(r2) * kernel.inv_h);
              real* t = sum[side_sees(nx, nz, off, -rx, -rz) ? 0 : 1];
              t[0] += wk;
              t[1] += opt.eos.pressure(p.rho[f]) * wk;
              t[2] += p.rho[f] * (gx * rx + gz * rz) * wk;
            }
          rho_own[w] = density(sum[0][0], sum[0][1], sum[0][2]);
          // a one-sided particle (kAllSides) sees every fluid particle: its other side is its own
          rho_other[w] = p.side[w] == kAllSides ? rho_own[w] : density(sum[1][0], sum[1][1], sum[1][2]);
        }
      }
    if (s.share_with_ghosts) s.share_with_ghosts(rho_own, rho_other);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i)
      if (p.kind[i] != Kind::Fluid) p.rho[i] = rho_own[i];
    return 0;
  });
}

}  // namespace sph
