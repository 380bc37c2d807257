#pragma once
// Wall pressure of Adami, Hu & Adams (2012, J. Comput. Phys. 231, eq. 27), "A generalized wall boundary
// condition for smoothed particle hydrodynamics": every boundary particle w takes the pressure the fluid
// around it implies, extrapolated hydrostatically,
//   p_w = [ sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf ] / sum_f W_wf,   r_wf = r_w - r_f,
// and the density of that pressure through the equation of state, instead of integrating its own
// continuity equation (the dynamic boundary of Crespo et al. 2007). A wall's density is then a function of
// the fluid's at every step and cannot drift: under long waves the continuity-integrated density of the
// first layer at a flume's far-end bed corner rose to 1022 kg/m^3 in 95 s (230 kPa against 95 kPa
// hydrostatic) and tore the fluid there (README, coupled flume at T = 12 s).
// A boundary particle with no fluid in reach keeps rho0; the pressure is not allowed below zero, as the
// dynamic boundary's density is not allowed below rho0 (no suction on walls). A particle of a two-sided wall
// takes two pressures, one from the fluid on each side of the wall's mid-plane, and acts on each side's fluid
// with that side's: a wall thinner than the kernel's reach then neither carries pressure through nor leaves
// either side with only the half of it that lies on its side of the mid-plane (with halves, the canonical
// chamber's front wall, three particles thick at dp = 0.33 m, let 15 fluid particles onto its mid-plane).
#include <vector>

#include "sph/core/cell_grid.hpp"
#include "sph/core/particles.hpp"
#include "sph/physics/interaction.hpp"

namespace sph {

// Sets p.rho of every boundary particle from the fluid around it (on its own side), and s.wall_rho_other from
// the fluid on the other side of a two-sided wall (elsewhere equal to p.rho). body_accel[b]: the acceleration of
// moving body b (index 0 and fixed walls: none). On several MPI ranks, s.share_with_ghosts hands the owned
// edge columns' values to the neighbours' ghosts (whose own neighbourhood is cut at the halo's rim).
void wall_pressure_adami2012(const PhysicsOptions& opt, const CellGrid& grid, ParticleStore& p,
                             const std::vector<Vec2>& body_accel, PairScratch& s);

}  // namespace sph
