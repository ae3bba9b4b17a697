// The Verlet list against brute force: every pair closer than cutoff + skin is listed once,
// built as the engine builds it (the store put in cell order, then build_in_cell_order).
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <utility>

#include "core/rng.hpp"
#include "engine/system.hpp"
#include "neighbor/verlet_list.hpp"

using namespace granseg;

TEST(VerletList, MatchesBruteForceAndHasNoDuplicates) {
  ParticleStore input = ParticleStore::spheres(0.5e-3, 4500);
  Rng rng(7);
  const Box box{{0, 0, 0}, {0.01, 0.006, 0.004}};
  for (int i = 0; i < 800; ++i)
    input.add({rng.uniform(0, 0.01), rng.uniform(0, 0.006), rng.uniform(0, 0.004)}, {}, {});
  // A few outside the domain must still be found (they are clamped into edge cells).
  input.add({-0.0002, 0.003, 0.002}, {}, {});
  input.add({0.0101, 0.003, 0.002}, {}, {});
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
