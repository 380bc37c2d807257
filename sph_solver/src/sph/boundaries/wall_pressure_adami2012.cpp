#include "sph/boundaries/wall_pressure_adami2012.hpp"

#include <algorithm>
#include <cmath>

namespace sph {

void wall_pressure_adami2012(const PhysicsOptions& opt, const CellGrid& grid, ParticleStore& p,
                             const std::vector<Vec2>& body_accel, PairScratch& s) {
  with_kernel(opt.kernel, opt.h, [&](auto kernel) {
    const std::size_t n = p.size();
    std::vector<real>& rho_wall = s.wall_rho;
    std::vector<real>& weight = s.wall_weight;
    rho_wall.assign(p.rho.begin(), p.rho.end());
    weight.assign(n, 0);
    const real supp2 = 4 * opt.h * opt.h;
    const real rho0 = opt.eos.rho0;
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
          real sum_w = 0, sum_p = 0, sum_rho_r = 0;
          for (int r = 0; r < nr; ++r)
            for (std::uint32_t f = nb[r].begin; f < nb[r].end; ++f) {
              if (p.kind[f] != Kind::Fluid) continue;
              const real rx = static_cast<real>(p.x[w] - p.x[f]), rz = static_cast<real>(p.z[w] - p.z[f]);
              const real r2 = rx * rx + rz * rz;
              if (r2 >= supp2 || !side_sees(nx, nz, off, -rx, -rz)) continue;
              const real wk = kernel.w(std::sqrt(r2) * kernel.inv_h);
              sum_w += wk;
              sum_p += opt.eos.pressure(p.rho[f]) * wk;
              sum_rho_r += p.rho[f] * (gx * rx + gz * rz) * wk;
            }
          weight[w] = sum_w;
          rho_wall[w] = sum_w > 0 ? opt.eos.density(std::max<real>(0, (sum_p + sum_rho_r) / sum_w)) : rho0;
        }
      }
    if (s.share_with_ghosts) s.share_with_ghosts(rho_wall, weight);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i)
      if (p.kind[i] != Kind::Fluid) p.rho[i] = rho_wall[i];
    return 0;
  });
}

}  // namespace sph
