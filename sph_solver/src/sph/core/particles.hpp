#pragma once
// Structure-of-arrays particle store. Every per-particle field lives in one vector so that a cell
// reorder, a removal, a checkpoint or (later) an MPI migration touches all fields through one list.
#include <cstdint>
#include <tuple>
#include <vector>

#include "sph/core/types.hpp"

namespace sph {

// The half of a two-sided wall a boundary particle is in, named by the outward normal of that half's face.
enum WallSide : std::uint16_t { kAllSides = 0, kSideMinusX = 1, kSidePlusX = 2, kSideMinusZ = 3, kSidePlusZ = 4 };

// A particle's side as a plane test: the outward normal (nx, nz) of its half and the distance `offset` to
// the mid-plane behind it; (0, 0, 1) for kAllSides, which every fluid particle passes.
inline void side_plane(std::uint16_t side, real side_offset, real& nx, real& nz, real& offset) {
  nx = side == kSideMinusX ? real(-1) : side == kSidePlusX ? real(1) : real(0);
  nz = side == kSideMinusZ ? real(-1) : side == kSidePlusZ ? real(1) : real(0);
  offset = side == kAllSides ? real(1) : side_offset;
}

// Whether a boundary particle with side plane (nx, nz, offset) acts on a fluid particle at (rx, rz) =
// r_fluid - r_boundary: the fluid is on the boundary particle's side of the mid-plane.
inline bool side_sees(real nx, real nz, real offset, real rx, real rz) { return rx * nx + rz * nz > -offset; }

struct ParticleStore {
  std::vector<pos_t> x, z;          // position (m)
  std::vector<real> vx, vz;         // velocity (m/s)
  std::vector<real> rho;            // density (kg/m^3)
  std::vector<real> mass;           // mass per unit width (kg/m)
  std::vector<Kind> kind;
  std::vector<std::uint16_t> body;  // index of the moving body a Moving particle belongs to
  std::vector<std::uint16_t> wall;  // 1 + index of the scene wall a boundary particle belongs to; 0 for fluid
  std::vector<std::uint32_t> id;    // stable identity across reorders, restarts and ranks

  // Integrator state: the previous level (Verlet) or the start of the step (symplectic, predictor-corrector).
  // x0, z0: the start of the step; Verlet needs none, and the run sets x0 for it only when an overtopping
  // gauge compares positions across the step.
  std::vector<pos_t> x0, z0;
  std::vector<real> vx0, vz0, rho0;

  // SPS sub-particle stress tau/rho (Dalrymple & Rogers 2006), symmetric 2x2.
  std::vector<real> tau_xx, tau_xz, tau_zz;

  // A wall with water on two opposite sides (scene key two_sided), so that the kernel does not carry pressure
  // through a wall thinner than its reach: with dbc each of its particles acts only on the fluid on its own
  // side of the wall's mid-plane; with adami2012 on both sides, with a pressure from each side's fluid.
  // side: 0 every particle; else the half it is in (WallSide); side_offset: its distance to the mid-plane
  // (m), which moves with it.
  std::vector<std::uint16_t> side;
  std::vector<real> side_offset;

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
  void push(pos_t px, pos_t pz, real m, real density, Kind k, std::uint16_t b = 0, std::uint16_t w = 0);

  // New order: particle new_i takes the fields of old particle order[new_i]. Applied to every field.
  void permute(const std::vector<std::uint32_t>& order);
  // The same with `before` and `after` slots left in front of and behind the reordered particles (their
  // contents unspecified, for the caller to fill): size() becomes before + order.size() + after.
  void permute(const std::vector<std::uint32_t>& order, std::size_t before, std::size_t after);

  // Calls f on every field vector (as a type-erased visitor), for permute, removal and I/O.
  template <class F>
  void for_each_field(F&& f) {
    f(x); f(z); f(vx); f(vz); f(rho); f(mass); f(kind); f(body); f(wall); f(id);
    f(x0); f(z0); f(vx0); f(vz0); f(rho0); f(tau_xx); f(tau_xz); f(tau_zz); f(side); f(side_offset);
  }

 private:
  // One spare buffer per field type: permute() gathers into it and swaps, so that a reorder every step
  // allocates nothing.
  std::tuple<std::vector<pos_t>, std::vector<real>, std::vector<Kind>, std::vector<std::uint16_t>,
             std::vector<std::uint32_t>>
      spare_;
};

}  // namespace sph
