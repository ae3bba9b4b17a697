// The Verlet list against brute force: every pair closer than cutoff + skin is listed once,
// built as the engine builds it (the store put in cell order, then build_in_cell_order).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "core/rng.hpp"
#include "engine/system.hpp"
#include "neighbor/verlet_list.hpp"

using namespace granseg;

// Two grids: 8 x 5 x 3 = 120 cells and 9 x 5 x 3 = 135, the second not a multiple of the cell
// sort's groups of 8 (its running sum ends in a scalar tail).
class VerletListBox : public ::testing::TestWithParam<double> {};
INSTANTIATE_TEST_SUITE_P(Grids, VerletListBox, ::testing::Values(0.01, 0.011));

TEST_P(VerletListBox, MatchesBruteForceAndHasNoDuplicates) {
  ParticleStore input = ParticleStore::spheres(0.5e-3, 4500);
  Rng rng(7);
  const double lx = GetParam();
  const Box box{{0, 0, 0}, {lx, 0.006, 0.004}};
  for (int i = 0; i < 800; ++i)
    input.add({rng.uniform(0, lx), rng.uniform(0, 0.006), rng.uniform(0, 0.004)}, {}, {});
  // A few outside the domain must still be found (they are clamped into edge cells).
  input.add({-0.0002, 0.003, 0.002}, {}, {});
  input.add({lx + 0.0001, 0.003, 0.002}, {}, {});
  const double cutoff = 1e-3, skin = 2e-4;
  VerletList list(cutoff, skin, box);
  std::vector<std::uint32_t> order;
  list.cell_order(input, order);
  ParticleStore p = ParticleStore::spheres(0.5e-3, 4500);
  for (const std::uint32_t k : order) p.add(input.position(k), {}, {});
  list.build_in_cell_order(p);
  std::set<std::pair<std::uint32_t, std::uint32_t>> listed;
  for (std::size_t k = 0; k < list.pairs(); ++k) {
    const std::uint32_t i = list.first()[k], j = list.second()[k];
    EXPECT_NE(j, i);
    EXPECT_TRUE(listed.insert({std::min(i, j), std::max(i, j)}).second) << "duplicate pair";
  }
  std::size_t expected = 0;
  const double rc2 = (cutoff + skin) * (cutoff + skin);
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      const double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j], dz = p.z[i] - p.z[j];
      if (dx * dx + dy * dy + dz * dz < rc2) {
        ++expected;
        EXPECT_TRUE(listed.count({i, j})) << i << "," << j;
      }
    }
  EXPECT_EQ(listed.size(), expected);
  EXPECT_GT(expected, 100u);
}

// cell_order is a stable sort of the particles by cell: the grid has floor(extent / (cutoff +
// skin)) equal cells per axis, a position outside the domain counts in the edge cell, and
// particles of one cell keep their store order. The expected cells here count the cell
// boundaries at or below each coordinate (no floor, no clamp; a NaN is at or above none); 9 x 5
// x 3 = 135 cells, not a multiple of the sort's groups of 8, and about 6 particles per cell, so
// that order within a cell matters.
TEST(VerletList, CellOrderIsAStableSortByCell) {
  const Box box{{0, 0, 0}, {0.011, 0.006, 0.004}};
  const double cutoff = 1e-3, skin = 2e-4;
  const int nc[3] = {9, 5, 3};  // floor(11 / 1.2), floor(6 / 1.2), floor(4 / 1.2)
  ParticleStore p = ParticleStore::spheres(0.5e-3, 4500);
  Rng rng(11);
  for (int i = 0; i < 800; ++i)
    p.add({rng.uniform(-0.001, 0.012), rng.uniform(-0.001, 0.007), rng.uniform(-0.001, 0.005)}, {}, {});
  p.add({-1e12, 1e12, 0.002}, {}, {});  // far stray: clamped, not converted out of range
  p.add({1e12, -1e12, 0.002}, {}, {});
  p.add({std::nan(""), 0.003, std::nan("")}, {}, {});  // a NaN counts in cell 0 along its axis, no stray write
  auto cell = [&](std::uint32_t i) {
    const double c[3] = {p.x[i], p.y[i], p.z[i]};
    int k[3];
    for (int a = 0; a < 3; ++a) {
      const double width = (box.hi[a] - box.lo[a]) / nc[a];
      k[a] = 0;
      for (int m = 1; m < nc[a]; ++m) k[a] += c[a] >= box.lo[a] + m * width ? 1 : 0;
    }
    return (k[2] * nc[1] + k[1]) * nc[0] + k[0];
  };
  std::vector<std::uint32_t> expected(p.size());
  for (std::uint32_t i = 0; i < p.size(); ++i) expected[i] = i;
  std::stable_sort(expected.begin(), expected.end(), [&](std::uint32_t a, std::uint32_t b) { return cell(a) < cell(b); });
  VerletList list(cutoff, skin, box);
  std::vector<std::uint32_t> order;
  list.cell_order(p, order);
  EXPECT_EQ(order, expected);
  EXPECT_EQ(cell(expected.front()), 0);
  EXPECT_EQ(cell(expected.back()), 9 * 5 * 3 - 1);
}

TEST(VerletList, RebuildOnlyAfterHalfSkinDisplacement) {
  VerletList list(1e-3, 2e-4, {{0, 0, 0}, {0.01, 0.01, 0.01}});
  const double half_skin = 1e-4;
  EXPECT_FALSE(list.needs_rebuild(0.0));
  EXPECT_FALSE(list.needs_rebuild(0.99 * half_skin * 0.99 * half_skin));
  EXPECT_TRUE(list.needs_rebuild(1.01 * half_skin * 1.01 * half_skin));
}

// The engine's drift loop measures the displacement since the last build: a particle pushed
// past half the skin (here by a wall-free ballistic flight) triggers one rebuild.
TEST(VerletList, EngineRebuildsAfterHalfSkinOfTravel) {
  SystemSetup s;
  s.particles = ParticleStore::spheres(0.5e-3, 4500);
  s.particles.add({0.002, 0.005, 0.005}, {0.1, 0, 0}, {});  // 0.1 m/s along x
  s.dt = 1e-5;                                               // 1 um per step
  s.skin = 2e-4;                                             // rebuild after 100 um = 100 steps
  s.domain = {{0, 0, 0}, {0.01, 0.01, 0.01}};
  System sys(std::move(s));
  const auto builds0 = sys.neighbor_list().builds();
  for (int k = 0; k < 99; ++k) sys.step();  // 99 um: less than skin/2
  EXPECT_EQ(sys.neighbor_list().builds(), builds0);
  sys.step();  // 100 um: on the boundary, either way is right
  sys.step();  // 101 um: past it
  EXPECT_EQ(sys.neighbor_list().builds(), builds0 + 1);
}
