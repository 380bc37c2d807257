#pragma once
// Domain decomposition into x-slabs of whole cell columns, one slab per MPI rank.
//
// Rank r owns the cell columns [cut[r], cut[r+1]) and every particle in them. Cells are 2h wide and numbered
// x-major, so after the cell sort a rank's particles are one contiguous block, and the halo a neighbour
// needs (everything within 2h of the slab edge) is exactly the first or last column of that block. The store
// is [ghosts from the left | owned | ghosts from the right], in cell order. Once per force evaluation,
// exchange() sorts the owned particles into cells in one pass of the same kind as a single rank's sort,
// which also finds the particles that crossed a slab edge (handed to their new owner before the sort, which
// takes in the ones arriving) and leaves out the previous ghosts; the edge columns a neighbour needs are
// packed through the sort's order before it is applied, and the one move of the sorted block writes it
// between the ghosts that came back. Apart from that sort, the work is in proportion to the ghosts and the
// migrants: nothing moves the owned block a second time or scans it again. The pair pass then runs unchanged
// over the slab's columns and its ghost columns; the ghosts' own derivatives are discarded (their
// neighbourhoods are one-sided), the pass takes the largest acceleration over the owned block only, and
// reduce_step_limits() takes the time-step limits across all ranks.
#include <cstdint>
#include <vector>

#include "sph/core/cell_grid.hpp"
#include "sph/core/particles.hpp"
#include "sph/parallel/communicator.hpp"
#include "sph/physics/interaction.hpp"

namespace sph {

class SlabDecomposition {
 public:
  SlabDecomposition(Communicator& comm, const CellGrid& grid);

  Communicator& comm() const { return *comm_; }
  const std::vector<int>& cuts() const { return cuts_; }
  // Cuts from a checkpoint written on the same number of ranks; false (cuts unchanged) otherwise.
  bool set_cuts(const std::vector<int>& cuts);
  // Cuts so that every rank carries about the same load, from the load per cell column summed over all
  // ranks (a fluid particle counts 1, a boundary particle kBoundaryWeight), at least one column each.
  void balance(const std::vector<double>& column_load);
  // Load per cell column of the particles [begin, end) of p; summed over all ranks if `global`.
  std::vector<double> column_load(const ParticleStore& p, std::size_t begin, std::size_t end, bool global) const;
  static constexpr double kBoundaryWeight = 0.5;  // boundary particles only sum continuity in the pair pass

  // Owner of the column holding x (x outside the grid: the nearest column's owner).
  int owner(pos_t x) const;
  bool owns_x(pos_t x) const { return owner(x) == comm_->rank(); }
  // Indices of the particles of a complete set (every rank holding all) that this rank owns, in order.
  std::vector<std::uint32_t> owned_indices(const ParticleStore& p) const;

  // The re-cut happens inside the next exchange(), where the derivatives are about to be recomputed.
  void request_rebalance() { rebalance_due_ = true; }
  void exchange(ParticleStore& p, CellGrid& grid, std::vector<LostParticle>& lost);
  // Largest fluid acceleration over owned particles (the force pass takes it over d.acc_begin..acc_end,
  // the owned block), smallest dt_cv, both over all ranks.
  void reduce_step_limits(Derivatives& d);

  // After exchange(): the values of a per-particle field (two, as a vector's components) of the owned edge
  // columns copied into the neighbours' ghosts of those particles, for what a first pass over the owned
  // particles computes and the pair pass reads of a ghost.
  void share_with_ghosts(std::vector<real>& a, std::vector<real>& b);

  std::size_t halo_front() const { return front_; }
  std::size_t halo_back() const { return back_; }
  void forget_halo() { front_ = back_ = 0; }  // after a restart: the store holds owned particles only

  struct Stats {
    double exchange_s = 0;  // migration, halo, their collectives and the time-step reduction (wall time)
    double mpi_s = 0;       // the part of exchange_s inside MPI calls (messages and the waits for other ranks)
    double sort_s = 0;      // the cell sort of the owned particles, which one rank does too (not in exchange_s)
    long exchanges = 0, rebalances = 0, migrated = 0;
    double ghosts = 0;      // summed over exchanges (mean = ghosts / exchanges)
  };
  const Stats& stats() const { return stats_; }

 private:
  // Hands the particles listed in leave_ (in store order) to their owners; appends the arriving ones.
  void migrate(ParticleStore& p, std::size_t leaving);
  // Cell starts for the whole grid: the left ghost column, the sorted owned block at `front`, the right one.
  void place_cell_starts(const ParticleStore& p, CellGrid& grid, std::size_t front, std::size_t owned,
                         std::size_t back) const;
  int column_owner(int cx) const;

  Communicator* comm_;
  const CellGrid* grid_;
  std::vector<int> cuts_;  // size() + 1 column indices
  std::size_t front_ = 0, back_ = 0;
  std::size_t left_edge_ = 0, right_edge_ = 0;  // owned particles in the first column; store index of the last's first
  bool rebalance_due_ = false;
  Stats stats_;
  // Scratch of the slab sort, kept between exchanges so that an exchange allocates nothing.
  std::vector<std::uint32_t> key_, hist_, order_, cstart_;
  std::vector<std::vector<std::uint32_t>> leave_;  // per thread: owned particles that left the slab
};

// Every field of particles, packed field by field (ParticleStore::for_each_field order), for transfers.
std::size_t particle_bytes(ParticleStore& p);
void pack_particles(ParticleStore& p, std::size_t begin, std::size_t end, std::vector<char>& out);
void pack_particles(ParticleStore& p, const std::vector<std::uint32_t>& idx, std::vector<char>& out);
void pack_particles_indexed(ParticleStore& p, const std::uint32_t* idx, std::size_t k, std::vector<char>& out);
// Adds the packed particles behind those in p; returns how many.
std::size_t append_particles(ParticleStore& p, const std::vector<char>& buf);
// Writes the packed particles over p[at, at + k) (p must hold them); returns k.
std::size_t unpack_particles(ParticleStore& p, const std::vector<char>& buf, std::size_t at);

}  // namespace sph
