#include "sph/parallel/slab_decomposition.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "sph/scene/scene.hpp"

namespace sph {

namespace {
using clock_type = std::chrono::steady_clock;
double since(clock_type::time_point t0) { return std::chrono::duration<double>(clock_type::now() - t0).count(); }

template <class V>
using value_of = typename std::remove_reference_t<V>::value_type;
}  // namespace

std::size_t particle_bytes(ParticleStore& p) {
  std::size_t b = 0;
  p.for_each_field([&](auto& v) { b += sizeof(value_of<decltype(v)>); });
  return b;
}

void pack_particles(ParticleStore& p, std::size_t begin, std::size_t end, std::vector<char>& out) {
  const std::size_t k = end - begin;
  std::size_t at = out.size();
  out.resize(at + k * particle_bytes(p));
  p.for_each_field([&](auto& v) {
    const std::size_t b = k * sizeof(value_of<decltype(v)>);
    if (b) std::memcpy(out.data() + at, v.data() + begin, b);
    at += b;
  });
}

void pack_particles(ParticleStore& p, const std::vector<std::uint32_t>& idx, std::vector<char>& out) {
  std::size_t at = out.size();
  out.resize(at + idx.size() * particle_bytes(p));
  p.for_each_field([&](auto& v) {
    using T = value_of<decltype(v)>;
    for (const std::uint32_t i : idx) {
      std::memcpy(out.data() + at, &v[i], sizeof(T));
      at += sizeof(T);
    }
  });
}

std::size_t append_particles(ParticleStore& p, const std::vector<char>& buf) {
  const std::size_t k = buf.size() / particle_bytes(p);
  const char* in = buf.data();
  p.for_each_field([&](auto& v) {
    const std::size_t n = v.size(), b = k * sizeof(value_of<decltype(v)>);
    v.resize(n + k);
    if (b) std::memcpy(v.data() + n, in, b);
    in += b;
  });
  return k;
}

std::size_t prepend_particles(ParticleStore& p, const std::vector<char>& buf) {
  const std::size_t k = buf.size() / particle_bytes(p);
  const char* in = buf.data();
  p.for_each_field([&](auto& v) {
    const std::size_t b = k * sizeof(value_of<decltype(v)>);
    v.insert(v.begin(), k, value_of<decltype(v)>{});
    if (b) std::memcpy(v.data(), in, b);
    in += b;
  });
  return k;
}

SlabDecomposition::SlabDecomposition(Communicator& comm, const CellGrid& grid) : comm_(&comm), grid_(&grid) {
  const int n = comm.size();
  if (grid.ncx() < n)
    throw SceneError("the domain is " + std::to_string(grid.ncx()) + " cell columns (2h) long: too few for " +
                             std::to_string(n) + " MPI ranks (each needs one at least)");
  cuts_.resize(n + 1);
  for (int r = 0; r <= n; ++r) cuts_[r] = static_cast<int>(static_cast<long>(grid.ncx()) * r / n);
}

bool SlabDecomposition::set_cuts(const std::vector<int>& cuts) {
  if (cuts.size() != cuts_.size() || cuts.front() != 0 || cuts.back() != grid_->ncx()) return false;
  for (std::size_t r = 1; r < cuts.size(); ++r)
    if (cuts[r] <= cuts[r - 1]) return false;
  cuts_ = cuts;
  return true;
}

void SlabDecomposition::balance(const std::vector<double>& load) {
  const int n = comm_->size(), ncx = grid_->ncx();
  double total = 0;
  for (double l : load) total += l;
  int c = 0;
  double below = 0;  // load of columns [0, c)
  for (int r = 1; r < n; ++r) {
    const double target = total * r / n;
    while (c < ncx && below + load[c] <= target) below += load[c++];
    // Column c straddles the target: it goes to whichever side leaves the cut closer to it.
    int cut = c;
    if (c < ncx && below + load[c] - target < target - below) cut = c + 1;
    cut = std::clamp(cut, cuts_[r - 1] + 1, ncx - (n - r));
    cuts_[r] = cut;
    while (c < cut) below += load[c++];
    while (c > cut) below -= load[--c];
  }
  cuts_[0] = 0;
  cuts_[n] = ncx;
}

std::vector<double> SlabDecomposition::column_load(const ParticleStore& p, std::size_t begin, std::size_t end,
                                                   bool global) const {
  std::vector<double> load(static_cast<std::size_t>(grid_->ncx()), 0.0);
  for (std::size_t i = begin; i < end; ++i) {
    if (!std::isfinite(p.x[i])) continue;
    const int cx = std::clamp(grid_->cell_x(std::clamp<pos_t>(p.x[i], -1e15, 1e15)), 0, grid_->ncx() - 1);
    load[cx] += p.kind[i] == Kind::Fluid ? 1.0 : kBoundaryWeight;
  }
  if (global) comm_->sum(load.data(), static_cast<int>(load.size()));
  return load;
}

int SlabDecomposition::column_owner(int cx) const {
  cx = std::clamp(cx, 0, grid_->ncx() - 1);
  return static_cast<int>(std::upper_bound(cuts_.begin() + 1, cuts_.end() - 1, cx) - (cuts_.begin() + 1));
}

int SlabDecomposition::owner(pos_t x) const {
  if (!std::isfinite(x)) return 0;
  return column_owner(grid_->cell_x(std::clamp<pos_t>(x, -1e15, 1e15)));
}

std::vector<std::uint32_t> SlabDecomposition::owned_indices(const ParticleStore& p) const {
  std::vector<std::uint32_t> idx;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (owner(p.x[i]) == comm_->rank()) idx.push_back(static_cast<std::uint32_t>(i));
  return idx;
}

void SlabDecomposition::migrate(ParticleStore& p) {
  const int me = comm_->rank(), n = comm_->size();
  const int lo = cuts_[me], hi = cuts_[me + 1];
  std::vector<int> dest(p.size(), me);
  bool far = rebalance_due_;
  long leaving = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    // Particles outside the grid stay: the cell sort removes them as lost, once, where they are.
    if (!grid_->inside(p.x[i], p.z[i])) continue;
    const int cx = grid_->cell_x(p.x[i]);
    if (cx >= lo && cx < hi) continue;
    dest[i] = column_owner(cx);
    far = far || std::abs(dest[i] - me) > 1;
    ++leaving;
  }
  // Normally a particle moves a fraction of h per step and goes at most to the next slab; a re-cut or a
  // particle flung further goes through one all-to-all instead.
  if (!rebalance_due_) far = comm_->max(far ? 1.0 : 0.0) > 0;
  std::vector<std::uint32_t> stay;
  stay.reserve(p.size() - leaving);
  std::vector<std::vector<std::uint32_t>> out(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (dest[i] == me) stay.push_back(static_cast<std::uint32_t>(i));
    else out[dest[i]].push_back(static_cast<std::uint32_t>(i));
  }
  stats_.migrated += leaving;
  if (far) {
    std::vector<std::vector<char>> send(static_cast<std::size_t>(n));
    for (int r = 0; r < n; ++r)
      if (r != me) pack_particles(p, out[r], send[r]);
    if (leaving) p.permute(stay);
    const auto recv = comm_->all_to_all(send);
    for (int r = 0; r < n; ++r)
      if (r != me) append_particles(p, recv[r]);
    return;
  }
  std::vector<char> sl, sr, rl, rr;
  if (me > 0) pack_particles(p, out[me - 1], sl);
  if (me + 1 < n) pack_particles(p, out[me + 1], sr);
  if (leaving) p.permute(stay);
  comm_->exchange_neighbours(sl, sr, rl, rr);
  append_particles(p, rl);
  append_particles(p, rr);
}

void SlabDecomposition::exchange(ParticleStore& p, CellGrid& grid, std::vector<LostParticle>& lost) {
  auto t0 = clock_type::now();
  const double mpi0 = comm_->seconds();
  const int me = comm_->rank(), n = comm_->size();
  if (front_ || back_) {
    const std::size_t keep_end = p.size() - back_;
    p.for_each_field([&](auto& v) {
      v.resize(keep_end);
      v.erase(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(front_));
    });
    front_ = back_ = 0;
  }
  if (rebalance_due_) {
    balance(column_load(p, 0, p.size(), true));
    ++stats_.rebalances;
  }
  migrate(p);
  rebalance_due_ = false;
  stats_.exchange_s += since(t0);

  grid.sort(p, lost);  // the sort a single rank does too

  t0 = clock_type::now();
  std::vector<char> sl, sr, rl, rr;
  const int ncz = grid.ncz();
  if (me > 0) {
    const CellRange r = grid.column_range(cuts_[me], 0, ncz - 1);
    pack_particles(p, r.begin, r.end, sl);
  }
  if (me + 1 < n) {
    const CellRange r = grid.column_range(cuts_[me + 1] - 1, 0, ncz - 1);
    pack_particles(p, r.begin, r.end, sr);
  }
  comm_->exchange_neighbours(sl, sr, rl, rr);
  front_ = prepend_particles(p, rl);
  back_ = append_particles(p, rr);
  // A ghost belongs to no wall here: a wall force sums over the boundary particles a rank owns.
  for (std::size_t i = 0; i < front_; ++i) p.wall[i] = 0;
  for (std::size_t i = p.size() - back_; i < p.size(); ++i) p.wall[i] = 0;
  // [left ghosts | owned | right ghosts] is already in cell order: this only rebuilds the cell starts.
  grid.sort(p, lost);
  ++stats_.exchanges;
  stats_.ghosts += static_cast<double>(front_ + back_);
  stats_.exchange_s += since(t0);
  stats_.mpi_s += comm_->seconds() - mpi0;
}

void SlabDecomposition::reduce_step_limits(const ParticleStore& p, Derivatives& d) {
  const auto t0 = clock_type::now();
  const double mpi0 = comm_->seconds();
  const std::size_t end = p.size() - back_;
  real m2 = 0;
#pragma omp parallel for schedule(static) reduction(max : m2)
  for (std::size_t i = front_; i < end; ++i)
    if (p.kind[i] == Kind::Fluid) m2 = std::max(m2, d.ax[i] * d.ax[i] + d.az[i] * d.az[i]);
  // A ghost's dt_cv is that of a subset of its neighbours, never below its owner's value: the min stands.
  double v[2] = {static_cast<double>(std::sqrt(m2)), -static_cast<double>(d.dt_cv)};
  comm_->max(v, 2);
  d.max_acc = static_cast<real>(v[0]);
  d.dt_cv = static_cast<real>(-v[1]);
  stats_.exchange_s += since(t0);
  stats_.mpi_s += comm_->seconds() - mpi0;
}

}  // namespace sph
