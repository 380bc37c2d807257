#pragma once
// Cell-linked list with cells as wide as the kernel support (2h). Cells are numbered x-major
// (index = cx * ncz + cz), so that the cells of one column, and the particles in them after the
// sort, are contiguous: a neighbour search visits three contiguous ranges, and an x-slab of the
// domain (an MPI rank's share) is one contiguous block of cells and particles.
#include <cstdint>
#include <vector>

#include "sph/core/particles.hpp"

namespace sph {

struct LostParticle {
  std::uint32_t id;
  pos_t x, z;
  Kind kind;
};

struct CellRange {
  std::uint32_t begin, end;
};

class CellGrid {
 public:
  CellGrid() = default;
  CellGrid(pos_t x_min, pos_t z_min, pos_t x_max, pos_t z_max, real cell_size);

  int ncx() const { return ncx_; }
  int ncz() const { return ncz_; }
  real cell_size() const { return cell_; }
  pos_t x_min() const { return x_min_; }
  pos_t z_min() const { return z_min_; }
  bool inside(pos_t x, pos_t z) const;
  // Whether sort() keeps a particle there (inside the grid and, for fluid, inside the fluid bounds).
  bool keeps(pos_t x, pos_t z, Kind k) const {
    return inside(x, z) && (k != Kind::Fluid || (x >= fb_.x0 && x <= fb_.x1 && z >= fb_.z0 && z <= fb_.z1));
  }
  // Fluid particles outside this box are removed by sort() (the scene's domain; walls may lie beyond it).
  void set_fluid_bounds(pos_t x_min, pos_t z_min, pos_t x_max, pos_t z_max) { fb_ = {x_min, z_min, x_max, z_max}; }

  // Reorders the particles by cell and rebuilds the cell starts. Particles outside the grid are removed
  // from the store and appended to `lost`. Returns true if the particle order changed.
  bool sort(ParticleStore& p, std::vector<LostParticle>& lost);

  std::uint32_t cell_begin(int cx, int cz) const { return start_[cx * ncz_ + cz]; }
  std::uint32_t cell_end(int cx, int cz) const { return start_[cx * ncz_ + cz + 1]; }
  // The particles of column cx in cells cz0..cz1 (clamped to the grid); empty outside it.
  CellRange column_range(int cx, int cz0, int cz1) const;
  // Neighbour-cell column ranges of cell (cx, cz): up to 3 ranges, returns how many.
  int neighbour_ranges(int cx, int cz, CellRange out[3]) const;
  int cell_x(pos_t x) const;
  int cell_z(pos_t z) const;
  // The ncx*ncz + 1 cell starts, for a caller that orders the particles itself (SlabDecomposition sorts
  // its slab and places the halo around it); it must leave them consistent with the store.
  std::vector<std::uint32_t>& starts() { return start_; }
  // The cell columns that can hold particles, [column_begin, column_end): all after sort(); on several
  // MPI ranks the slab with its ghost columns (set with the cell starts), so that the pair pass skips the
  // other ranks' columns.
  int column_begin() const { return col0_; }
  int column_end() const { return col1_; }
  void set_columns(int begin, int end) { col0_ = begin; col1_ = end; }

 private:
  pos_t x_min_ = 0, z_min_ = 0;
  real cell_ = 1;
  double inv_cell_ = 1;
  int ncx_ = 0, ncz_ = 0;
  int col0_ = 0, col1_ = 0;
  struct Box { pos_t x0, z0, x1, z1; };
  Box fb_{-1e300, -1e300, 1e300, 1e300};
  std::vector<std::uint32_t> start_;  // ncx*ncz + 1 offsets
  std::vector<std::uint32_t> key_, hist_, order_;
};

}  // namespace sph
