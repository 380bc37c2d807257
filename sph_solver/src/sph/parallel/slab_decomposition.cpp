#include "sph/parallel/slab_decomposition.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include <omp.h>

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

void pack_particles_indexed(ParticleStore& p, const std::uint32_t* idx, std::size_t k, std::vector<char>& out) {
  std::size_t at = out.size();
  out.resize(at + k * particle_bytes(p));
  p.for_each_field([&](auto& v) {
    using T = value_of<decltype(v)>;
    char* o = out.data() + at;
    for (std::size_t j = 0; j < k; ++j) std::memcpy(o + j * sizeof(T), &v[idx[j]], sizeof(T));
    at += k * sizeof(T);
  });
}

void pack_particles(ParticleStore& p, const std::vector<std::uint32_t>& idx, std::vector<char>& out) {
  pack_particles_indexed(p, idx.data(), idx.size(), out);
}

std::size_t unpack_particles(ParticleStore& p, const std::vector<char>& buf, std::size_t at) {
  const std::size_t k = buf.size() / particle_bytes(p);
  const char* in = buf.data();
  p.for_each_field([&](auto& v) {
    const std::size_t b = k * sizeof(value_of<decltype(v)>);
    if (b) std::memcpy(v.data() + at, in, b);
    in += b;
  });
  return k;
}

std::size_t append_particles(ParticleStore& p, const std::vector<char>& buf) {
  const std::size_t n = p.size(), k = buf.size() / particle_bytes(p);
  p.resize(n + k);
  return unpack_particles(p, buf, n);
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

void SlabDecomposition::migrate(ParticleStore& p, std::size_t leaving) {
  const int me = comm_->rank(), n = comm_->size();
  std::vector<std::vector<std::uint32_t>> out(static_cast<std::size_t>(n));
  bool far = rebalance_due_;
  for (const auto& list : leave_)
    for (const std::uint32_t i : list) {
      const int dest = column_owner(grid_->cell_x(p.x[i]));
      far = far || std::abs(dest - me) > 1;
      out[dest].push_back(i);
    }
  // Normally a particle moves a fraction of h per step and goes at most to the next slab; a re-cut or a
  // particle flung further goes through one all-to-all instead.
  if (!rebalance_due_) far = comm_->max(far ? 1.0 : 0.0) > 0;
  stats_.migrated += static_cast<long>(leaving);
  if (far) {
    std::vector<std::vector<char>> send(static_cast<std::size_t>(n));
    for (int r = 0; r < n; ++r)
      if (r != me) pack_particles(p, out[r], send[r]);
    const auto recv = comm_->all_to_all(send);
    for (int r = 0; r < n; ++r)
      if (r != me) append_particles(p, recv[r]);
    return;
  }
  std::vector<char> sl, sr, rl, rr;
  if (me > 0) pack_particles(p, out[me - 1], sl);
  if (me + 1 < n) pack_particles(p, out[me + 1], sr);
  comm_->exchange_neighbours(sl, sr, rl, rr);
  append_particles(p, rl);
  append_particles(p, rr);
}

namespace {
constexpr std::uint32_t kOutside = std::numeric_limits<std::uint32_t>::max();  // lost, as in CellGrid::sort
constexpr std::uint32_t kDropped = kOutside - 1;  // an old ghost or a particle handed to another rank
}  // namespace

void SlabDecomposition::exchange(ParticleStore& p, CellGrid& grid, std::vector<LostParticle>& lost) {
  auto t0 = clock_type::now();
  const double mpi0 = comm_->seconds();
  const int me = comm_->rank(), n = comm_->size();
  const std::size_t size0 = p.size(), begin = front_, end = size0 - back_;
  if (rebalance_due_) {
    balance(column_load(p, begin, end, true));
    ++stats_.rebalances;
  }
  const int ncz = grid.ncz(), lo = cuts_[me], hi = cuts_[me + 1];
  const std::uint32_t c0 = static_cast<std::uint32_t>(lo) * ncz, ncells = static_cast<std::uint32_t>(hi - lo) * ncz;
  stats_.exchange_s += since(t0);

  // 1. Cell keys of the owned particles: the pass a single rank's sort makes, which also finds those that
  //    left the slab (inside the grid, in another rank's column) and notes them per thread, in store order.
  //    Particles outside the grid stay: the sort removes them as lost, once, where they are. The old ghosts
  //    are dropped. Every owned particle is looked at (it costs one comparison in a pass the sort makes
  //    anyway), not only the edge columns: the time step bounds the accelerations and the neighbours'
  //    relative velocities, not |v|, so nothing guarantees that a particle crosses at most one column a step.
  t0 = clock_type::now();
  key_.resize(size0);
  const int nt = omp_get_max_threads();
  leave_.resize(static_cast<std::size_t>(nt));
  for (auto& l : leave_) l.clear();
  std::size_t leaving = 0, outside = 0;
  bool in_order = true;  // the owned keys already ascend (nothing left, nothing lost): the sort moves nothing
  int chunks = 1;
#pragma omp parallel num_threads(nt) reduction(+ : leaving, outside) reduction(&& : in_order)
  {
    const int t = omp_get_thread_num(), used = omp_get_num_threads();
    if (t == 0) chunks = used;
    const std::size_t a = begin + (end - begin) * t / used, b = begin + (end - begin) * (t + 1) / used;
    std::vector<std::uint32_t>& mine = leave_[t];
    std::uint32_t prev = 0;
    for (std::size_t i = a; i < b; ++i) {
      const pos_t x = p.x[i], z = p.z[i];
      std::uint32_t k = kOutside;
      if (grid.inside(x, z)) {
        const int cx = grid.cell_x(x);
        if (cx < lo || cx >= hi) {
          k = kDropped;
          mine.push_back(static_cast<std::uint32_t>(i));
        } else if (grid.keeps(x, z, p.kind[i])) {
          k = static_cast<std::uint32_t>(cx * ncz + grid.cell_z(z));
        }
      }
      key_[i] = k;
      in_order = in_order && k < kDropped && k >= prev;
      prev = k;
      leaving += k == kDropped;
      outside += k == kOutside;
    }
  }
  for (int t = 1; t < chunks && in_order; ++t) {  // across the chunk edges
    const std::size_t a = begin + (end - begin) * t / chunks;
    if (a > begin && a < end && key_[a] < key_[a - 1]) in_order = false;
  }
  std::fill(key_.begin(), key_.begin() + static_cast<std::ptrdiff_t>(begin), kDropped);
  std::fill(key_.begin() + static_cast<std::ptrdiff_t>(end), key_.end(), kDropped);
  stats_.sort_s += since(t0);

  // 2. Migration: the leavers go to their owners, the arrivals are appended behind the old back ghosts.
  t0 = clock_type::now();
  migrate(p, leaving);
  rebalance_due_ = false;
  const std::size_t size1 = p.size();
  key_.resize(size1);
  for (std::size_t i = size0; i < size1; ++i) {
    const int cx = grid.cell_x(p.x[i]);
    if (!grid.keeps(p.x[i], p.z[i], p.kind[i])) { key_[i] = kOutside; ++outside; continue; }
    if (cx < lo || cx >= hi) throw std::logic_error("slab exchange: a migrated particle outside the slab it was sent to");
    key_[i] = static_cast<std::uint32_t>(cx * ncz + grid.cell_z(p.z[i]));
  }
  in_order = in_order && size1 == size0;
  stats_.exchange_s += since(t0);

  // 3. Counting sort of the kept particles by cell, stable, over the store order [owned that stayed |
  //    arrivals] (what a sort after erasing the ghosts and appending the arrivals would see): each thread
  //    counts and scatters its own contiguous chunk, so the order is the serial one at any thread count.
  t0 = clock_type::now();
  if (outside)
    for (std::size_t i = 0; i < size1; ++i)
      if (key_[i] == kOutside) lost.push_back({p.id[i], p.x[i], p.z[i], p.kind[i]});
  hist_.assign(static_cast<std::size_t>(nt) * ncells, 0);
  cstart_.resize(static_cast<std::size_t>(ncells) + 1);
  std::size_t kept = 0;
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num(), used = omp_get_num_threads();
    const std::size_t a = size1 * t / used, b = size1 * (t + 1) / used;
    std::uint32_t* h = &hist_[static_cast<std::size_t>(t) * ncells];
    for (std::size_t i = a; i < b; ++i)
      if (key_[i] < kDropped) ++h[key_[i] - c0];
#pragma omp barrier
#pragma omp single
    {
      std::uint32_t run = 0;
      for (std::size_t c = 0; c < ncells; ++c) {
        cstart_[c] = run;
        for (int u = 0; u < used; ++u) {
          const std::uint32_t k = hist_[static_cast<std::size_t>(u) * ncells + c];
          hist_[static_cast<std::size_t>(u) * ncells + c] = run;  // becomes thread u's write cursor in cell c
          run += k;
        }
      }
      cstart_[ncells] = run;
      kept = run;
      order_.resize(run);
    }
    if (!in_order)
      for (std::size_t i = a; i < b; ++i)
        if (key_[i] < kDropped) order_[h[key_[i] - c0]++] = static_cast<std::uint32_t>(i);
  }
  if (in_order)
    for (std::size_t k = 0; k < kept; ++k) order_[k] = static_cast<std::uint32_t>(begin + k);
  stats_.sort_s += since(t0);

  // 4. Halo: the edge columns of the sorted slab, gathered through the sort's order before it is applied.
  t0 = clock_type::now();
  std::vector<char> sl, sr, rl, rr;
  if (me > 0) pack_particles_indexed(p, order_.data(), cstart_[ncz], sl);
  if (me + 1 < n) {
    const std::uint32_t from = cstart_[ncells - ncz];
    pack_particles_indexed(p, order_.data() + from, kept - from, sr);
  }
  comm_->exchange_neighbours(sl, sr, rl, rr);
  const std::size_t bytes = particle_bytes(p), front = rl.size() / bytes, back = rr.size() / bytes;
  stats_.exchange_s += since(t0);

  // 5. The sorted slab between the new ghosts: [ghosts from the left | owned | ghosts from the right].
  t0 = clock_type::now();
  const bool in_place = in_order && front == front_ && back == back_;  // nothing moves: only the ghosts change
  if (!in_place) p.permute(order_, front, back);
  stats_.sort_s += since(t0);
  t0 = clock_type::now();
  unpack_particles(p, rl, 0);
  unpack_particles(p, rr, front + kept);
  // A ghost belongs to no wall here: a wall force sums over the boundary particles a rank owns.
  std::fill(p.wall.begin(), p.wall.begin() + static_cast<std::ptrdiff_t>(front), std::uint16_t{0});
  std::fill(p.wall.end() - static_cast<std::ptrdiff_t>(back), p.wall.end(), std::uint16_t{0});
  front_ = front;
  back_ = back;
  left_edge_ = cstart_[ncz];
  right_edge_ = front + cstart_[ncells - ncz];
  place_cell_starts(p, grid, front, kept, back);
  ++stats_.exchanges;
  stats_.ghosts += static_cast<double>(front_ + back_);
  stats_.exchange_s += since(t0);
  stats_.mpi_s += comm_->seconds() - mpi0;
}

void SlabDecomposition::place_cell_starts(const ParticleStore& p, CellGrid& grid, std::size_t front,
                                          std::size_t owned, std::size_t back) const {
  const int me = comm_->rank(), ncz = grid.ncz(), lo = cuts_[me], hi = cuts_[me + 1];
  std::vector<std::uint32_t>& start = grid.starts();
  const std::size_t ncells = start.size() - 1;
  // One ghost column of `count` particles from `at` on, in cell order (its owner sorted it): its cell starts.
  const auto ghost_column = [&](int cx, std::size_t at, std::size_t count) {
    std::uint32_t* s = &start[static_cast<std::size_t>(cx) * ncz];
    std::size_t i = at;
    for (int cz = 0; cz < ncz; ++cz) {
      s[cz] = static_cast<std::uint32_t>(i);
      while (i < at + count && grid.cell_z(p.z[i]) == cz) ++i;
    }
    if (i != at + count) throw std::logic_error("slab exchange: ghosts out of cell order");
  };
  const std::size_t left_end = me > 0 ? static_cast<std::size_t>(lo - 1) * ncz : static_cast<std::size_t>(lo) * ncz;
  std::fill(start.begin(), start.begin() + static_cast<std::ptrdiff_t>(left_end), 0u);
  if (me > 0) ghost_column(lo - 1, 0, front);
  const std::uint32_t* cs = cstart_.data();
  std::uint32_t* s = &start[static_cast<std::size_t>(lo) * ncz];
  const std::size_t nown = static_cast<std::size_t>(hi - lo) * ncz;
  for (std::size_t c = 0; c < nown; ++c) s[c] = static_cast<std::uint32_t>(front + cs[c]);
  std::size_t right_begin = static_cast<std::size_t>(hi) * ncz;
  if (me + 1 < comm_->size()) {
    ghost_column(hi, front + owned, back);
    right_begin += ncz;
  }
  std::fill(start.begin() + static_cast<std::ptrdiff_t>(right_begin), start.begin() + static_cast<std::ptrdiff_t>(ncells) + 1,
            static_cast<std::uint32_t>(front + owned + back));
  grid.set_columns(me > 0 ? lo - 1 : lo, static_cast<int>(right_begin / ncz));
}

void SlabDecomposition::share_with_ghosts(std::vector<real>& a, std::vector<real>& b) {
  const auto t0 = clock_type::now();
  const double mpi0 = comm_->seconds();
  const int me = comm_->rank(), n = comm_->size();
  const std::size_t size = a.size(), owned_end = size - back_;
  // [a | b] of a run of particles, as bytes.
  const auto pack = [&](std::size_t from, std::size_t to, std::vector<char>& out) {
    const std::size_t k = (to - from) * sizeof(real);
    out.resize(2 * k);
    std::memcpy(out.data(), a.data() + from, k);
    std::memcpy(out.data() + k, b.data() + from, k);
  };
  const auto unpack = [&](const std::vector<char>& in, std::size_t at, std::size_t count) {
    if (in.size() != 2 * count * sizeof(real)) throw std::logic_error("slab exchange: ghost field size mismatch");
    std::memcpy(a.data() + at, in.data(), count * sizeof(real));
    std::memcpy(b.data() + at, in.data() + count * sizeof(real), count * sizeof(real));
  };
  std::vector<char> sl, sr, rl, rr;
  if (me > 0) pack(front_, front_ + left_edge_, sl);
  if (me + 1 < n) pack(right_edge_, owned_end, sr);
  comm_->exchange_neighbours(sl, sr, rl, rr);
  if (me > 0) unpack(rl, 0, front_);
  if (me + 1 < n) unpack(rr, owned_end, back_);
  stats_.exchange_s += since(t0);
  stats_.mpi_s += comm_->seconds() - mpi0;
}

void SlabDecomposition::reduce_step_limits(Derivatives& d) {
  const auto t0 = clock_type::now();
  const double mpi0 = comm_->seconds();
  // A ghost's dt_cv is that of a subset of its neighbours, never below its owner's value: the min stands.
  double v[2] = {static_cast<double>(d.max_acc), -static_cast<double>(d.dt_cv)};
  comm_->max(v, 2);
  d.max_acc = static_cast<real>(v[0]);
  d.dt_cv = static_cast<real>(-v[1]);
  stats_.exchange_s += since(t0);
  stats_.mpi_s += comm_->seconds() - mpi0;
}

}  // namespace sph
