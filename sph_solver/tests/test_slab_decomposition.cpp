// The slab exchange's own cell sort (one pass that also drops the old ghosts and finds the particles
// that left the slab) orders the particles, drops escapees and sets the cell starts exactly as
// CellGrid::sort does. On one rank (no MPI in the unit tests) the slab is the whole grid, without ghosts;
// the multi-rank halo is covered by tests/test_mpi.py.
#include <gtest/gtest.h>

#include <random>

#include <omp.h>

#include "sph/core/cell_grid.hpp"
#include "sph/parallel/slab_decomposition.hpp"

using namespace sph;

namespace {

void expect_same(ParticleStore& a, ParticleStore& b, const CellGrid& ga, const CellGrid& gb) {
  ASSERT_EQ(a.size(), b.size());
  std::vector<char> pa, pb;
  pack_particles(a, 0, a.size(), pa);
  pack_particles(b, 0, b.size(), pb);
  EXPECT_TRUE(pa == pb);  // every field, bit for bit
  for (int cx = 0; cx < ga.ncx(); ++cx)
    for (int cz = 0; cz < ga.ncz(); ++cz) {
      ASSERT_EQ(ga.cell_begin(cx, cz), gb.cell_begin(cx, cz)) << cx << " " << cz;
      ASSERT_EQ(ga.cell_end(cx, cz), gb.cell_end(cx, cz)) << cx << " " << cz;
    }
}

}  // namespace

TEST(SlabDecomposition, OneRankSortsAsTheCellGrid) {
  for (const int threads : {1, 3}) {
    const int saved = omp_get_max_threads();
    omp_set_num_threads(threads);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> ux(-0.05, 1.05), uz(-0.02, 0.6), step(-0.01, 0.01);
    ParticleStore a;
    for (int i = 0; i < 4000; ++i) {
      a.push(ux(rng), uz(rng), 1, 1000 + i % 13, i % 5 ? Kind::Fluid : (i % 2 ? Kind::Wall : Kind::Moving));
      a.wall.back() = a.kind.back() == Kind::Fluid ? 0 : 1;
    }
    ParticleStore b = a;
    CellGrid ga(0, 0, 1, 0.6, 0.026f), gb = ga;
    ga.set_fluid_bounds(0.02, 0, 0.98, 0.58);
    gb.set_fluid_bounds(0.02, 0, 0.98, 0.58);
    Communicator& one = Communicator::world();
    ASSERT_EQ(one.size(), 1);
    SlabDecomposition slabs(one, gb);
    std::vector<LostParticle> la, lb;
    for (int round = 0; round < 4; ++round) {
      ga.sort(a, la);
      slabs.exchange(b, gb, lb);
      EXPECT_EQ(slabs.halo_front(), 0u);
      EXPECT_EQ(slabs.halo_back(), 0u);
      expect_same(a, b, ga, gb);
      ASSERT_EQ(la.size(), lb.size());
      for (std::size_t k = 0; k < la.size(); ++k) EXPECT_EQ(la[k].id, lb[k].id);
      if (round == 2) continue;  // the next round sorts a store already in order
      for (std::size_t i = 0; i < a.size(); ++i) {
        const double dx = step(rng), dz = step(rng);
        a.x[i] += dx; b.x[i] += dx;
        a.z[i] += dz; b.z[i] += dz;
      }
    }
    EXPECT_GT(la.size(), 0u);
    EXPECT_EQ(slabs.stats().migrated, 0);
    omp_set_num_threads(saved);
  }
}
