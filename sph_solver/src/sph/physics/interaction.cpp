#include "sph/physics/interaction.hpp"

#include <algorithm>
#include <cmath>

#include "sph/physics/artificial_viscosity_monaghan1992.hpp"
#include "sph/physics/delta_sph_antuono2010.hpp"
#include "sph/physics/delta_sph_molteni2009.hpp"
#include "sph/physics/density_diffusion_fourtakas2019.hpp"
#include "sph/physics/kernel_gradient_correction_bonet_lok1999.hpp"
#include "sph/physics/laminar_viscosity_lo_shao2002.hpp"
#include "sph/physics/particle_shifting_sun2017.hpp"
#include "sph/physics/sps_dalrymple_rogers2006.hpp"

namespace sph {

void Derivatives::resize(std::size_t n, bool advect, bool sps) {
  ax.resize(n); az.resize(n); drho.resize(n);
  advect_x.resize(advect ? n : 0); advect_z.resize(advect ? n : 0);
  tau_xx.resize(sps ? n : 0); tau_xz.resize(sps ? n : 0); tau_zz.resize(sps ? n : 0);
}

namespace {

// Per-particle quantities the pair loop reads: float positions, P/rho^2, sound speed. With adami2012 and a
// two-sided wall in the scene also the boundary particles' other-side P/rho^2 and sound speed; returns whether
// it filled those.
bool prepare(const PhysicsOptions& opt, const CellGrid& grid, const ParticleStore& p, PairScratch& s) {
  const std::size_t n = p.size();
  s.x.resize(n); s.z.resize(n); s.p_rho2.resize(n); s.cs.resize(n); s.fluid.resize(n);
  s.side_nx.resize(n); s.side_nz.resize(n); s.side_offset.resize(n);
  const pos_t x0 = grid.x_min(), z0 = grid.z_min();
  bool two_sided = false;
#pragma omp parallel for schedule(static) reduction(|| : two_sided)
  for (std::size_t i = 0; i < n; ++i) {
    s.x[i] = static_cast<real>(p.x[i] - x0);
    s.z[i] = static_cast<real>(p.z[i] - z0);
    const real rho = p.rho[i];
    const real pr = opt.eos.pressure(rho);
    s.p_rho2[i] = pr / (rho * rho);
    s.cs[i] = opt.eos.sound_speed(rho);
    s.fluid[i] = p.kind[i] == Kind::Fluid ? 1 : 0;
    side_plane(p.side[i], p.side_offset[i], s.side_nx[i], s.side_nz[i], s.side_offset[i]);
    two_sided = two_sided || p.side[i] != kAllSides;
  }
  if (opt.boundary != BoundaryKind::Adami2012 || !two_sided) return false;
  // no wall pressure pass ran (a unit test's pair pass alone): each side is the particle's own
  if (s.wall_rho_other.size() != n) s.wall_rho_other.assign(p.rho.begin(), p.rho.end());
  s.p_rho2_other.resize(n); s.cs_other.resize(n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const real ro = s.wall_rho_other[i];
    s.p_rho2_other[i] = p.side[i] == kAllSides ? s.p_rho2[i] : opt.eos.pressure(ro) / (ro * ro);
    s.cs_other[i] = p.side[i] == kAllSides ? s.cs[i] : opt.eos.sound_speed(ro);
  }
  return true;
}

// Monaghan's (2000) tensile-instability term's factor for a particle with P/rho^2 = p_rho2.
inline real tensile_factor(real p_rho2) { return p_rho2 * (p_rho2 > 0 ? 0.01f : -0.2f); }

template <class K, class V, class D, bool Xsph, bool Shift, bool Kgc>
void interact(const PhysicsOptions& opt, const CellGrid& grid, const ParticleStore& p, PairScratch& s,
              Derivatives& d) {
  const bool far_values = prepare(opt, grid, p, s);
  const K kernel(opt.h);
  const real h = opt.h, eta2 = 0.01f * h * h, supp2 = 4 * h * h, tiny = 1e-12f * h * h;
  const real c0 = opt.eos.c0;
  const real dc = opt.delta * h * c0;
  const real w_dp = kernel.w(opt.dp / h);
  const bool dbc = opt.boundary == BoundaryKind::Dbc;
  ParticleShiftingSun2017 shift{};
  if constexpr (Shift) {
    // U: the largest fluid speed (on several MPI ranks, among the particles this rank holds)
    real u2 = 0;
#pragma omp parallel for schedule(static) reduction(max : u2)
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.kind[i] == Kind::Fluid) u2 = std::max(u2, p.vx[i] * p.vx[i] + p.vz[i] * p.vz[i]);
    shift = {opt.shifting * h * std::sqrt(u2), 1 / w_dp};
  }

  V visc{};
  if constexpr (std::is_same_v<V, ArtificialViscosityMonaghan1992>) visc = {opt.alpha, h, eta2};
  if constexpr (std::is_same_v<V, LaminarViscosityLoShao2002>) visc = {opt.nu, eta2};
  if constexpr (std::is_same_v<V, SpsDalrympleRogers2006>) visc = {{opt.nu, eta2}, opt.sps_cs, opt.sps_ci, opt.dp};
  D diff{};
  if constexpr (std::is_same_v<D, DeltaSphMolteni2009> || std::is_same_v<D, DeltaSphAntuono2010>) diff = {dc, eta2};
  if constexpr (std::is_same_v<D, DensityDiffusionFourtakas2019>) {
    const real k = opt.eos.rho0 / opt.eos.B;
    diff = {dc, eta2, opt.eos.rho0, opt.eos.gamma, opt.gx * k, opt.gz * k};
  }

  const real* __restrict xs = s.x.data();
  const real* __restrict zs = s.z.data();
  const real* __restrict vx = p.vx.data();
  const real* __restrict vz = p.vz.data();
  const real* __restrict rho = p.rho.data();
  const real* __restrict mass = p.mass.data();
  const real* __restrict prho2 = s.p_rho2.data();
  const real* __restrict cs = s.cs.data();
  const real* __restrict fluid = s.fluid.data();
  // A boundary particle's values for the fluid on the far side of its two-sided wall's mid-plane: adami2012's
  // pressure of that side; else its own (dbc masks the pair out instead), read from the same arrays, which
  // costs a scene without a two-sided wall no memory traffic.
  const real* __restrict rho_far = far_values ? s.wall_rho_other.data() : rho;
  const real* __restrict prho2_far = far_values ? s.p_rho2_other.data() : prho2;
  const real* __restrict cs_far = far_values ? s.cs_other.data() : cs;
  const real* __restrict snx = s.side_nx.data();
  const real* __restrict snz = s.side_nz.data();
  const real* __restrict soff = s.side_offset.data();
  const real* __restrict tau_xx = p.tau_xx.data();
  const real* __restrict tau_xz = p.tau_xz.data();
  const real* __restrict tau_zz = p.tau_zz.data();

  constexpr bool gradient = requires { requires D::renormalised_gradient; };
  if constexpr (gradient) {
    D::gradient(kernel, grid, p, xs, zs, fluid, s.volume, s.grad_rho_x, s.grad_rho_z);
    if (s.share_with_ghosts) s.share_with_ghosts(s.grad_rho_x, s.grad_rho_z);
  }
  const real* __restrict grx = s.grad_rho_x.data();
  const real* __restrict grz = s.grad_rho_z.data();
  if constexpr (Kgc) {
    // the neighbours the momentum sum below sees; by value, so that the matrix loop reads no pointer through
    // the closure (which kept it from vectorising)
    const auto sees = [dbc, snx, snz, soff](std::size_t j, real rx, real rz) { return !dbc || side_sees(snx[j], snz[j], soff[j], rx, rz); };
    KernelGradientCorrectionBonetLok1999::matrices(kernel, grid, p, xs, zs, fluid, sees, s.kgc_xx, s.kgc_xz, s.kgc_zz);
    if (s.share_with_ghosts) {
      s.share_with_ghosts(s.kgc_xx, s.kgc_xz);
      s.share_with_ghosts(s.kgc_zz, s.kgc_zz);  // the exchange takes two fields; the same one twice is harmless
    }
  }
  const real* __restrict kxx = s.kgc_xx.data();
  const real* __restrict kxz = s.kgc_xz.data();
  const real* __restrict kzz = s.kgc_zz.data();

  real max_acc2 = 0, dt_cv = 1e30f;
  const std::size_t acc_begin = d.acc_begin, acc_end = d.acc_end;
  const int cx0 = grid.column_begin(), cx1 = grid.column_end(), ncz = grid.ncz();
#pragma omp parallel for schedule(dynamic, 4) reduction(max : max_acc2) reduction(min : dt_cv)
  for (int cx = cx0; cx < cx1; ++cx) {
    for (int cz = 0; cz < ncz; ++cz) {
      CellRange nb[3];
      const int nr = grid.neighbour_ranges(cx, cz, nb);
      for (std::uint32_t i = grid.cell_begin(cx, cz); i < grid.cell_end(cx, cz); ++i) {
        const real xi = xs[i], zi = zs[i], vxi = vx[i], vzi = vz[i], rhoi = rho[i], pi2 = prho2[i], ci = cs[i];
        real ax = 0, az = 0, drho = 0, visc_max = 0, xsx = 0, xsz = 0;
        real gxx = 0, gxz = 0, gzx = 0, gzz = 0;  // velocity gradient du/dx, du/dz, dw/dx, dw/dz
        real cgx = 0, cgz = 0, acx = 0, acz = 0, divr = 0;  // shifting: grad C, G, div r
        if (!fluid[i]) {
          // Boundary particle, no force. Dynamic boundary: density from continuity with the fluid around it (on
          // its side of a two-sided wall); adami2012: none, its density was set from the fluid's before this pass.
          const real nxi = snx[i], nzi = snz[i], offi = soff[i];
          for (int r = 0; dbc && r < nr; ++r) {
#pragma omp simd reduction(+ : drho)
            for (std::size_t j = nb[r].begin; j < nb[r].end; ++j) {
              const real rx = xi - xs[j], rz = zi - zs[j];
              const real r2 = squared_distance(rx, rz, tiny);
              const real in = (r2 < supp2 && r2 > tiny && side_sees(nxi, nzi, offi, -rx, -rz)) ? fluid[j] : real(0);
              const real fac = in * kernel.fac_in(std::sqrt(r2) * kernel.inv_h);
              drho += mass[j] * fac * ((vxi - vx[j]) * rx + (vzi - vz[j]) * rz);
            }
          }
          d.ax[i] = 0; d.az[i] = 0; d.drho[i] = drho;
          continue;
        }
        const real tensile_i = K::tensile_correction ? tensile_factor(pi2) : real(0);
        // kgc: the pressure term's sums sum_j m_j P_i/rho_i^2 grad_i W_ij and sum_j m_j P_j/rho_j^2 B_j grad_i W_ij
        real px = 0, pz = 0, tx = 0, tz = 0;
        for (int r = 0; r < nr; ++r) {
          // Every candidate of the range is computed and pairs outside the support are masked to zero,
          // so that this loop runs in SIMD lanes.
#pragma omp simd reduction(+ : ax, az, drho, xsx, xsz, gxx, gxz, gzx, gzz, px, pz, tx, tz, cgx, cgz, acx, acz, divr) reduction(max : visc_max)
          for (std::size_t j = nb[r].begin; j < nb[r].end; ++j) {  // size_t: a plain induction for the vectoriser
            const real rx = xi - xs[j], rz = zi - zs[j];
            const real r2 = squared_distance(rx, rz, tiny);
            // i on j's side of a two-sided wall's mid-plane (fluid j: always). dbc: a wall particle acts only on
            // its side's fluid; adami2012: on both, with the pressure of the side i is on.
            const bool near = side_sees(snx[j], snz[j], soff[j], rx, rz);
            const real in = (r2 < supp2 && r2 > tiny && (near || !dbc)) ? real(1) : real(0);
            const real rhoj = near ? rho[j] : rho_far[j], pj2 = near ? prho2[j] : prho2_far[j];
            const real q = std::sqrt(r2) * kernel.inv_h;
            Pair pr{rx, rz, r2, in * kernel.fac_in(q), vxi - vx[j], vzi - vz[j], rhoi, rhoj, mass[j], ci,
                    near ? cs[j] : cs_far[j]};
            const real gx = pr.fac * rx, gz = pr.fac * rz;
            drho += pr.m_j * (pr.dvx * gx + pr.dvz * gz);
            real pij = pi2 + pj2;
            real own_j = pj2;  // j's share of pij (kgc only)
            if constexpr (K::tensile_correction) {
              const real f = kernel.w_in(q) / w_dp, f2 = f * f;
              pij += (tensile_i + tensile_factor(pj2)) * f2 * f2;
              if constexpr (Kgc) own_j += tensile_factor(pj2) * f2 * f2;
            }
            real vax = 0, vaz = 0;
            const real pressure_ij = pij;
            visc.pair(pr, pij, vax, vaz);
            if constexpr (Kgc) {
              // Each particle's pressure through its own B; what artificial viscosity added to pij (Pi_ij,
              // symmetric) stays uncorrected, which keeps the pair force antisymmetric.
              const real viscous_ij = pij - pressure_ij;
              ax += vax - pr.m_j * viscous_ij * gx;
              az += vaz - pr.m_j * viscous_ij * gz;
              const real mi = pr.m_j * (pressure_ij - own_j), mj = pr.m_j * own_j;
              px += mi * gx;
              pz += mi * gz;
              tx += mj * (kxx[j] * gx + kxz[j] * gz);
              tz += mj * (kxz[j] * gx + kzz[j] * gz);
            } else {
              ax += vax - pr.m_j * pij * gx;
              az += vaz - pr.m_j * pij * gz;
            }
            visc_max = std::max(visc_max, in * std::abs(h * (pr.dvx * rx + pr.dvz * rz) / (r2 + eta2)));
            if constexpr (gradient) drho += fluid[j] * diff.pair(pr, grx[i] + grx[j], grz[i] + grz[j]);
            else if constexpr (D::active) drho += fluid[j] * diff.pair(pr);
            if constexpr (V::sps) {
              const real vol = pr.m_j / pr.rho_j;
              gxx -= vol * pr.dvx * gx; gxz -= vol * pr.dvx * gz;
              gzx -= vol * pr.dvz * gx; gzz -= vol * pr.dvz * gz;
              const real a = 1 / (rhoi * rhoi), b = 1 / (pr.rho_j * pr.rho_j);
              const real txx = tau_xx[i] * a + tau_xx[j] * b;
              const real txz = tau_xz[i] * a + tau_xz[j] * b;
              const real tzz = tau_zz[i] * a + tau_zz[j] * b;
              ax += pr.m_j * (txx * gx + txz * gz);
              az += pr.m_j * (txz * gx + tzz * gz);
            }
            if constexpr (Shift) shift.pair(pr.m_j / pr.rho_j, in * kernel.w_in(q), gx, gz, pr.fac * r2, cgx, cgz, acx, acz, divr);
            if constexpr (Xsph) {
              const real wm = in * fluid[j] * pr.m_j * kernel.w_in(q) / (0.5f * (rhoi + pr.rho_j));
              xsx -= wm * pr.dvx;
              xsz -= wm * pr.dvz;
            }
          }
        }
        if constexpr (Kgc) {
          // B_i applied once to i's part of the sum here rather than in every pair
          ax -= kxx[i] * px + kxz[i] * pz + tx;
          az -= kxz[i] * px + kzz[i] * pz + tz;
        }
        ax += opt.gx;
        az += opt.gz;
        d.ax[i] = ax; d.az[i] = az; d.drho[i] = drho;
        if constexpr (Xsph || Shift) {
          real ux = 0, uz = 0;
          if constexpr (Xsph) { ux = opt.xsph_eps * xsx; uz = opt.xsph_eps * xsz; }
          if constexpr (Shift) {
            real sx, sz;
            shift.velocity({cgx, cgz, acx, acz, divr}, sx, sz);
            ux += sx; uz += sz;
          }
          d.advect_x[i] = ux; d.advect_z[i] = uz;
        }
        if constexpr (V::sps) {
          const auto t = visc.stress(rhoi, gxx, gxz, gzx, gzz);
          d.tau_xx[i] = t.xx; d.tau_xz[i] = t.xz; d.tau_zz[i] = t.zz;
        }
        if (i >= acc_begin && i < acc_end) max_acc2 = std::max(max_acc2, ax * ax + az * az);
        dt_cv = std::min(dt_cv, h / (c0 + visc_max));
      }
    }
  }
  if constexpr (V::sps) {
    // Boundary particles carry no SPS stress.
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!fluid[i]) d.tau_xx[i] = d.tau_xz[i] = d.tau_zz[i] = 0;
  }
  d.max_acc = std::sqrt(max_acc2);
  d.dt_cv = dt_cv;
}

template <class K, class V, class D, bool Xsph, bool Shift>
ForceFunction pick_gradient(bool kgc) {
  return kgc ? &interact<K, V, D, Xsph, Shift, true> : &interact<K, V, D, Xsph, Shift, false>;
}

template <class K, class V, class D>
ForceFunction pick_advection(bool xsph, bool shift, bool kgc) {
  if (shift) return xsph ? pick_gradient<K, V, D, true, true>(kgc) : pick_gradient<K, V, D, false, true>(kgc);
  return xsph ? pick_gradient<K, V, D, true, false>(kgc) : pick_gradient<K, V, D, false, false>(kgc);
}

template <class K, class V>
ForceFunction pick_diffusion(DiffusionKind d, bool xsph, bool shift, bool kgc) {
  switch (d) {
    case DiffusionKind::Molteni2009: return pick_advection<K, V, DeltaSphMolteni2009>(xsph, shift, kgc);
    case DiffusionKind::Fourtakas2019: return pick_advection<K, V, DensityDiffusionFourtakas2019>(xsph, shift, kgc);
    case DiffusionKind::Antuono2010: return pick_advection<K, V, DeltaSphAntuono2010>(xsph, shift, kgc);
    case DiffusionKind::None: break;
  }
  return pick_advection<K, V, NoDensityDiffusion>(xsph, shift, kgc);
}

template <class K>
ForceFunction pick_viscosity(const PhysicsOptions& o) {
  const bool xsph = o.xsph_eps > 0, shift = o.shifting > 0, kgc = o.gradient_correction == GradientCorrection::BonetLok1999;
  switch (o.viscosity) {
    case ViscosityKind::Laminar: return pick_diffusion<K, LaminarViscosityLoShao2002>(o.diffusion, xsph, shift, kgc);
    case ViscosityKind::LaminarSps: return pick_diffusion<K, SpsDalrympleRogers2006>(o.diffusion, xsph, shift, kgc);
    case ViscosityKind::Artificial: break;
  }
  return pick_diffusion<K, ArtificialViscosityMonaghan1992>(o.diffusion, xsph, shift, kgc);
}

}  // namespace

ForceFunction select_force_function(const PhysicsOptions& opt) {
  return with_kernel(opt.kernel, opt.h, [&](auto k) { return pick_viscosity<decltype(k)>(opt); });
}

void shepard_filter(const PhysicsOptions& opt, const CellGrid& grid, ParticleStore& p) {
  with_kernel(opt.kernel, opt.h, [&](auto kernel) {
    std::vector<real> filtered(p.rho);
    const real supp2 = 4 * opt.h * opt.h;
    const real w0 = kernel.w(0);
#pragma omp parallel for schedule(dynamic, 4)
    for (int cx = 0; cx < grid.ncx(); ++cx)
      for (int cz = 0; cz < grid.ncz(); ++cz) {
        CellRange nb[3];
        const int nr = grid.neighbour_ranges(cx, cz, nb);
        for (std::uint32_t i = grid.cell_begin(cx, cz); i < grid.cell_end(cx, cz); ++i) {
          if (p.kind[i] != Kind::Fluid) continue;
          real num = p.mass[i] * w0, den = p.mass[i] / p.rho[i] * w0;
          for (int r = 0; r < nr; ++r)
            for (std::uint32_t j = nb[r].begin; j < nb[r].end; ++j) {
              if (j == i || p.kind[j] != Kind::Fluid) continue;
              const real rx = static_cast<real>(p.x[i] - p.x[j]), rz = static_cast<real>(p.z[i] - p.z[j]);
              const real r2 = rx * rx + rz * rz;
              if (r2 >= supp2) continue;
              const real w = kernel.w(std::sqrt(r2) * kernel.inv_h);
              num += p.mass[j] * w;
              den += p.mass[j] / p.rho[j] * w;
            }
          filtered[i] = num / den;
        }
      }
    p.rho.swap(filtered);
    return 0;
  });
}

PointSample sample_point(const PhysicsOptions& opt, const CellGrid& grid, const ParticleStore& p, pos_t x, pos_t z) {
  return with_kernel(opt.kernel, opt.h, [&](auto kernel) {
    PointSample s;
    const real supp2 = 4 * opt.h * opt.h;
    const int cx = grid.cell_x(x), cz = grid.cell_z(z);
    real psum = 0, uxs = 0, uzs = 0;
    for (int dx = -1; dx <= 1; ++dx) {
      const CellRange r = grid.column_range(cx + dx, cz - 1, cz + 1);
      for (std::uint32_t j = r.begin; j < r.end; ++j) {
        if (p.kind[j] != Kind::Fluid) continue;
        const real rx = static_cast<real>(x - p.x[j]), rz = static_cast<real>(z - p.z[j]);
        const real r2 = rx * rx + rz * rz;
        if (r2 >= supp2) continue;
        const real vw = p.mass[j] / p.rho[j] * kernel.w(std::sqrt(r2) * kernel.inv_h);
        s.volume_sum += vw;
        psum += vw * opt.eos.pressure(p.rho[j]);
        uxs += vw * p.vx[j];
        uzs += vw * p.vz[j];
      }
    }
    if (s.volume_sum > 0) {
      s.pressure = psum / s.volume_sum;
      s.vx = uxs / s.volume_sum;
      s.vz = uzs / s.volume_sum;
    }
    return s;
  });
}

namespace {
// The fluid's force on groups of boundary particles: group(b) is the slot (0 .. n - 1) particle b adds to, or -1.
template <class Group>
std::vector<Vec2> boundary_forces(const PhysicsOptions& opt, const CellGrid& grid, const ParticleStore& p,
                                  const std::vector<real>& rho_other, std::size_t n, Group group) {
  return with_kernel(opt.kernel, opt.h, [&](auto kernel) {
    const real supp2 = 4 * opt.h * opt.h, eta2 = 0.01f * opt.h * opt.h;
    const bool artificial = opt.viscosity == ViscosityKind::Artificial;
    const bool both_sides = opt.boundary == BoundaryKind::Adami2012;  // as in the pair pass
    const std::vector<real>& rho_far = rho_other.size() == p.size() ? rho_other : p.rho;
    std::vector<double> fx(n, 0.0), fz(n, 0.0);
    double* sx = fx.data();
    double* sz = fz.data();
#pragma omp parallel for schedule(dynamic, 64) reduction(+ : sx[:n], sz[:n])
    for (std::size_t b = 0; b < p.size(); ++b) {
      const long slot = group(b);
      if (slot < 0) continue;
      real bnx, bnz, boff;
      side_plane(p.side[b], p.side_offset[b], bnx, bnz, boff);
      const int cx = grid.cell_x(p.x[b]), cz = grid.cell_z(p.z[b]);
      for (int dx = -1; dx <= 1; ++dx) {
        const CellRange r = grid.column_range(cx + dx, cz - 1, cz + 1);
        for (std::uint32_t j = r.begin; j < r.end; ++j) {
          if (p.kind[j] != Kind::Fluid) continue;
          const real rx = static_cast<real>(p.x[j] - p.x[b]), rz = static_cast<real>(p.z[j] - p.z[b]);
          const real r2 = rx * rx + rz * rz;
          const bool near = side_sees(bnx, bnz, boff, rx, rz);
          if (r2 >= supp2 || r2 <= 0 || !(near || both_sides)) continue;
          const real rb = near ? p.rho[b] : rho_far[b];
          const real fac = kernel.fac(std::sqrt(r2) * kernel.inv_h);
          real pij = opt.eos.pressure(p.rho[j]) / (p.rho[j] * p.rho[j]) + opt.eos.pressure(rb) / (rb * rb);
          const real vdotr = (p.vx[j] - p.vx[b]) * rx + (p.vz[j] - p.vz[b]) * rz;
          if (artificial && vdotr < 0)
            pij -= opt.alpha * (opt.eos.sound_speed(p.rho[j]) + opt.eos.sound_speed(rb)) * (opt.h * vdotr / (r2 + eta2)) /
                   (p.rho[j] + rb);
          const double k = static_cast<double>(p.mass[j]) * p.mass[b] * pij * fac;
          sx[slot] += k * rx;
          sz[slot] += k * rz;
        }
      }
    }
    std::vector<Vec2> f(n);
    for (std::size_t k = 0; k < n; ++k) f[k] = {static_cast<real>(fx[k]), static_cast<real>(fz[k])};
    return f;
  });
}
}  // namespace

Vec2 wall_force(const PhysicsOptions& opt, const CellGrid& grid, const ParticleStore& p,
                const std::vector<real>& rho_other, int wall, double lo_x, double lo_z, double hi_x, double hi_z) {
  return boundary_forces(opt, grid, p, rho_other, 1, [&](std::size_t b) -> long {
    return p.wall[b] == wall && p.x[b] >= lo_x && p.x[b] <= hi_x && p.z[b] >= lo_z && p.z[b] <= hi_z ? 0 : -1;
  })[0];
}

std::vector<Vec2> body_forces(const PhysicsOptions& opt, const CellGrid& grid, const ParticleStore& p,
                              const std::vector<real>& rho_other, std::size_t bodies, std::size_t begin,
                              std::size_t end) {
  return boundary_forces(opt, grid, p, rho_other, bodies, [&](std::size_t b) -> long {
    const bool counted = b >= begin && b < end && p.kind[b] == Kind::Moving && p.body[b] < bodies;
    return counted ? static_cast<long>(p.body[b]) : -1;
  });
}

}  // namespace sph
