#include "sph/core/cell_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <omp.h>

namespace sph {

namespace {
constexpr std::uint32_t kOutside = std::numeric_limits<std::uint32_t>::max();
}

CellGrid::CellGrid(pos_t x_min, pos_t z_min, pos_t x_max, pos_t z_max, real cell_size)
    : x_min_(x_min), z_min_(z_min), cell_(cell_size), inv_cell_(1.0 / cell_size) {
  ncx_ = std::max(1, static_cast<int>(std::ceil((x_max - x_min) * inv_cell_)));
  ncz_ = std::max(1, static_cast<int>(std::ceil((z_max - z_min) * inv_cell_)));
  start_.assign(static_cast<std::size_t>(ncx_) * ncz_ + 1, 0);
  col1_ = ncx_;
}

int CellGrid::cell_x(pos_t x) const { return static_cast<int>(std::floor((x - x_min_) * inv_cell_)); }
int CellGrid::cell_z(pos_t z) const { return static_cast<int>(std::floor((z - z_min_) * inv_cell_)); }

bool CellGrid::inside(pos_t x, pos_t z) const {
  const int cx = cell_x(x), cz = cell_z(z);
  return cx >= 0 && cx < ncx_ && cz >= 0 && cz < ncz_ && std::isfinite(x) && std::isfinite(z);
}

bool CellGrid::sort(ParticleStore& p, std::vector<LostParticle>& lost) {
  const std::size_t n = p.size();
  const std::size_t ncells = static_cast<std::size_t>(ncx_) * ncz_;
  col0_ = 0;
  col1_ = ncx_;
  key_.resize(n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i)
  {
    key_[i] = keeps(p.x[i], p.z[i], p.kind[i]) ? static_cast<std::uint32_t>(cell_x(p.x[i]) * ncz_ + cell_z(p.z[i]))
                                                : kOutside;
  }
  bool sorted = true;
#pragma omp parallel for schedule(static) reduction(&& : sorted)
  for (std::size_t i = 0; i < n; ++i)
    if (key_[i] == kOutside || (i > 0 && key_[i] < key_[i - 1])) sorted = false;
  // Counting sort by cell, stable: each thread counts and then scatters its own contiguous chunk, placed
  // after the chunks of lower threads within every cell, so the order is the serial one at any thread count.
  for (std::size_t i = 0; i < n; ++i)
    if (key_[i] == kOutside) lost.push_back({p.id[i], p.x[i], p.z[i], p.kind[i]});
  const int nt = omp_get_max_threads();
  hist_.assign(static_cast<std::size_t>(nt) * ncells, 0);
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num(), used = omp_get_num_threads();
    const std::size_t lo = n * t / used, hi = n * (t + 1) / used;
    std::uint32_t* h = &hist_[static_cast<std::size_t>(t) * ncells];
    for (std::size_t i = lo; i < hi; ++i)
      if (key_[i] != kOutside) ++h[key_[i]];
#pragma omp barrier
#pragma omp single
    {
      std::uint32_t run = 0;
      for (std::size_t c = 0; c < ncells; ++c) {
        start_[c] = run;
        for (int u = 0; u < used; ++u) {
          const std::uint32_t k = hist_[static_cast<std::size_t>(u) * ncells + c];
          hist_[static_cast<std::size_t>(u) * ncells + c] = run;  // becomes thread u's write cursor in cell c
          run += k;
        }
      }
      start_[ncells] = run;
      order_.resize(run);
    }
    if (!sorted)
      for (std::size_t i = lo; i < hi; ++i)
        if (key_[i] != kOutside) order_[h[key_[i]]++] = static_cast<std::uint32_t>(i);
  }
  if (sorted) return false;
  p.permute(order_);
  return true;
}

CellRange CellGrid::column_range(int cx, int cz0, int cz1) const {
  cz0 = std::max(cz0, 0);
  cz1 = std::min(cz1, ncz_ - 1);
  if (cx < 0 || cx >= ncx_ || cz0 > cz1) return {0, 0};
  return {start_[cx * ncz_ + cz0], start_[cx * ncz_ + cz1 + 1]};
}

int CellGrid::neighbour_ranges(int cx, int cz, CellRange out[3]) const {
  int n = 0;
  for (int dx = -1; dx <= 1; ++dx) {
    const CellRange r = column_range(cx + dx, cz - 1, cz + 1);
    if (r.end > r.begin) out[n++] = r;
  }
  return n;
}

}  // namespace sph
