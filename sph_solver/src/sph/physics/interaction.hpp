#pragma once
// The particle-interaction pass: continuity, momentum, viscosity, density diffusion, XSPH, particle shifting
// and the SPS velocity gradient, in one sweep over neighbour pairs. The physics choices are template parameters
// of the pass, so a scene pays only for the terms it uses; select_force_function picks the instance.
#include <functional>
#include <vector>

#include "sph/core/cell_grid.hpp"
#include "sph/core/particles.hpp"
#include "sph/kernels/kernels.hpp"
#include "sph/physics/tait_eos.hpp"

namespace sph {

enum class ViscosityKind { Artificial, Laminar, LaminarSps };
enum class DiffusionKind { None, Molteni2009, Fourtakas2019, Antuono2010 };
// How a boundary particle gets its density: its own continuity equation (the dynamic boundary of Crespo,
// Gomez-Gesteira & Dalrymple 2007) or the fluid's pressure around it (Adami, Hu & Adams 2012).
enum class BoundaryKind { Dbc, Adami2012 };
// The pressure gradient's kernel gradient as it is, or corrected (Bonet & Lok 1999).
enum class GradientCorrection { None, BonetLok1999 };

inline constexpr const char* viscosity_names = "artificial, laminar, laminar_sps";
inline constexpr const char* diffusion_names = "none, molteni2009, fourtakas2019, antuono2010";

struct PhysicsOptions {
  KernelKind kernel = KernelKind::Quadratic;
  ViscosityKind viscosity = ViscosityKind::Artificial;
  DiffusionKind diffusion = DiffusionKind::None;
  BoundaryKind boundary = BoundaryKind::Dbc;
  GradientCorrection gradient_correction = GradientCorrection::None;
  real dp = 0, h = 0;
  TaitEOS eos;
  real gx = 0, gz = -9.81f;
  real alpha = 0.01f;              // artificial viscosity
  real nu = 1e-6f;                 // kinematic viscosity (laminar, laminar_sps)
  real sps_cs = 0.12f, sps_ci = 0.0066f;
  real delta = 0.1f;               // density diffusion coefficient
  real xsph_eps = 0;               // XSPH (Monaghan 1989); 0 = off
  real shifting = 0;               // particle shifting's coefficient A (Sun et al. 2017); 0 = off
  bool advects() const { return xsph_eps > 0 || shifting > 0; }
};

struct Derivatives {
  std::vector<real> ax, az, drho;
  // What the position update adds to a particle's velocity, XSPH's correction and particle shifting's
  // velocity (only with PhysicsOptions::advects())
  std::vector<real> advect_x, advect_z;
  std::vector<real> tau_xx, tau_xz, tau_zz;    // SPS stress for the next evaluation
  real max_acc = 0;                            // largest fluid |a| (m/s^2) over [acc_begin, acc_end)
  // The particles max_acc covers: all of them, or on several MPI ranks the owned block (the ghosts'
  // one-sided sums are left out), set by State::evaluate.
  std::size_t acc_begin = 0, acc_end = static_cast<std::size_t>(-1);
  real dt_cv = 0;                              // min_i h / (c0 + max_j |h v_ij.r_ij / (r^2 + eta^2)|)
  void resize(std::size_t n, bool advect, bool sps);
};

// Per-evaluation float copies of what the pair loop reads, in cell order.
struct PairScratch {
  std::vector<real> x, z, p_rho2, cs;
  std::vector<real> fluid;  // 1 for fluid, 0 for boundary particles
  std::vector<real> side_nx, side_nz, side_offset;  // a two-sided wall's halves (ParticleStore::side); (0, 0, 1) else
  std::vector<real> grad_rho_x, grad_rho_z, volume;  // renormalised density gradient, m/rho (antuono2010)
  std::vector<real> kgc_xx, kgc_xz, kgc_zz;          // kernel gradient correction matrix (bonet_lok1999)
  // adami2012: a boundary particle's density from the fluid on its own side and on the other side of a
  // two-sided wall (wall_pressure_adami2012), and the other side's P/rho^2 and sound speed
  std::vector<real> wall_rho, wall_rho_other, p_rho2_other, cs_other;
  // On several MPI ranks: copies a per-particle field of the owned edge columns into the neighbours' ghosts,
  // for what a first pass computes and the pair pass reads of a ghost (the density gradient).
  std::function<void(std::vector<real>&, std::vector<real>&)> share_with_ghosts;
};

using ForceFunction = void (*)(const PhysicsOptions&, const CellGrid&, const ParticleStore&, PairScratch&,
                               Derivatives&);

ForceFunction select_force_function(const PhysicsOptions& opt);

// Shepard (zeroth-order) density filter over fluid particles: rho_i = sum m_j W_ij / sum (m_j/rho_j) W_ij.
void shepard_filter(const PhysicsOptions& opt, const CellGrid& grid, ParticleStore& p);

// Kernel interpolation at a point over fluid particles: returns sum_j (m_j/rho_j) W and fills the
// Shepard-normalised pressure and velocity there (zero where no fluid is within the support).
struct PointSample {
  real volume_sum = 0, pressure = 0, vx = 0, vz = 0;
};
PointSample sample_point(const PhysicsOptions& opt, const CellGrid& grid, const ParticleStore& p, pos_t x, pos_t z);

// Force per unit width exerted by the fluid on the boundary particles of one wall (1 + wall index) inside
// the box [lo, hi]: the reaction to the pressure and artificial-viscosity terms the fluid feels from them,
// F = sum_b sum_j m_j m_b (P_j/rho_j^2 + P_b/rho_b^2 + Pi_jb) grad_j W_jb (N/m). rho_other: the boundary
// particles' other-side densities (PairScratch::wall_rho_other of the last evaluation, adami2012); any other
// size: p.rho.
Vec2 wall_force(const PhysicsOptions& opt, const CellGrid& grid, const ParticleStore& p,
                const std::vector<real>& rho_other, int wall, double lo_x, double lo_z, double hi_x, double hi_z);
// The same force on each moving body, indexed by body number (0 .. bodies - 1; a layered paddle: one per row),
// from the boundary particles p[begin, end) (a rank's own: its ghosts keep their body numbers).
std::vector<Vec2> body_forces(const PhysicsOptions& opt, const CellGrid& grid, const ParticleStore& p,
                              const std::vector<real>& rho_other, std::size_t bodies, std::size_t begin,
                              std::size_t end);

}  // namespace sph
