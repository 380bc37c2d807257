// The cell-linked list finds exactly the neighbours a brute-force search finds, and drops escapees.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include <omp.h>

#include "sph/core/cell_grid.hpp"

using namespace sph;

TEST(CellGrid, NeighboursMatchBruteForce) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> ux(0.0, 1.0), uz(0.0, 0.6);
  ParticleStore p;
  for (int i = 0; i < 3000; ++i) p.push(ux(rng), uz(rng), 1, 1000, i % 7 ? Kind::Fluid : Kind::Wall);
  const real h = 0.013f, support = 2 * h;
  CellGrid grid(0, 0, 1, 0.6, support);
  std::vector<LostParticle> lost;
  EXPECT_TRUE(grid.sort(p, lost));
  EXPECT_TRUE(lost.empty());
  for (int cx = 0; cx < grid.ncx(); ++cx)
    for (int cz = 0; cz < grid.ncz(); ++cz) {
      CellRange nb[3];
      const int nr = grid.neighbour_ranges(cx, cz, nb);
      for (std::uint32_t i = grid.cell_begin(cx, cz); i < grid.cell_end(cx, cz); ++i) {
        std::set<std::uint32_t> found, expected;
        for (int r = 0; r < nr; ++r)
          for (std::uint32_t j = nb[r].begin; j < nb[r].end; ++j)
            if (j != i && std::hypot(p.x[i] - p.x[j], p.z[i] - p.z[j]) < support) found.insert(p.id[j]);
        for (std::uint32_t j = 0; j < p.size(); ++j)
          if (j != i && std::hypot(p.x[i] - p.x[j], p.z[i] - p.z[j]) < support) expected.insert(p.id[j]);
        ASSERT_EQ(found, expected) << "particle " << p.id[i];
      }
    }
  // A sorted store stays as it is.
  EXPECT_FALSE(grid.sort(p, lost));
}

TEST(CellGrid, SortKeepsFieldsTogetherAndRemovesEscapees) {
  ParticleStore p;
  p.push(0.9, 0.1, 1, 1001, Kind::Fluid);
  p.push(0.1, 0.1, 2, 1002, Kind::Fluid);
  p.push(1.5, 0.1, 3, 1003, Kind::Fluid);  // outside
  p.push(0.5, 0.5, 4, 1004, Kind::Wall);
  CellGrid grid(0, 0, 1, 1, 0.1f);
  std::vector<LostParticle> lost;
  grid.sort(p, lost);
  ASSERT_EQ(p.size(), 3u);
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_EQ(lost[0].id, 2u);
  EXPECT_DOUBLE_EQ(lost[0].x, 1.5);
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_FLOAT_EQ(p.rho[i], 1000 + p.mass[i]);
  EXPECT_TRUE(std::is_sorted(p.x.begin(), p.x.end()));
}

TEST(CellGrid, SortOrderDoesNotDependOnTheThreadCount) {
  auto sorted_ids = [](int threads) {
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    ParticleStore p;
    for (int i = 0; i < 5000; ++i) p.push(u(rng), u(rng), 1, 1000, Kind::Fluid);
    CellGrid grid(0, 0, 1, 1, 0.03f);
    std::vector<LostParticle> lost;
    const int before = omp_get_max_threads();
    omp_set_num_threads(threads);
    grid.sort(p, lost);
    omp_set_num_threads(before);
    return p.id;
  };
  EXPECT_EQ(sorted_ids(1), sorted_ids(2));
  EXPECT_EQ(sorted_ids(1), sorted_ids(3));
}
