// The multi-level grid finds exactly the pairs the O(N²) oracle finds.
#include <gtest/gtest.h>

#include <set>

#include "dem/neighbor/pair_search.hpp"
#include "support/scenes.hpp"

using namespace grainlab;
using namespace grainlab::dem;

TEST(PairSearch, MultilevelEqualsBruteForceOnPolydisperseClouds) {
  Rng rng(3);
  for (int trial = 0; trial < 6; ++trial) {
    const std::size_t n = 1500;
    const double ratio = trial < 2 ? 1.1 : (trial < 4 ? 10.0 : 40.0);
    std::vector<Vec3> x(n);
    std::vector<double> r(n);
    for (std::size_t k = 0; k < n; ++k) {
      // Log-uniform radii; some positions snapped to a lattice to land on cell boundaries.
      r[k] = 1e-4 * std::pow(ratio, rng.uniform());
      for (int a = 0; a < 3; ++a) {
        x[k][a] = rng.uniform(0, 5e-3);
        if (k % 7 == 0) x[k][a] = std::round(x[k][a] / 2e-4) * 2e-4;
      }
    }
    const double skin = 2e-5;
    std::vector<PairKey> fast, oracle;
    find_pairs_multilevel(x, r, skin, 2, fast);
    find_pairs_brute_force(x, r, skin, oracle);
    EXPECT_EQ(fast, oracle) << "trial " << trial << " ratio " << ratio;
    EXPECT_FALSE(oracle.empty());
  }
}

TEST(PairSearch, LevelsGrowWithTheSizeRatio) {
  std::vector<double> mono = {1.0, 1.05, 1.1};
  std::vector<double> wide = {1.0, 3.0, 10.0};
  EXPECT_EQ(multilevel_level_count(mono), 1);
  EXPECT_EQ(multilevel_level_count(wide), 4);
}

TEST(PairSearch, WorldContactsEqualBruteForceAfterManySteps) {
  // A polydisperse gas with collisions: every overlapping pair found by brute force at the end
  // must be a contact of the world (the skin logic never misses one), and vice versa.
  auto box = test::cube_box(8e-3);
  auto s = test::random_cloud(300, 0.1e-3, 0.8e-3, box, 21, 2500.0, 2.0);
  WorldDef def;
  def.skin = 2e-5;
  auto w = World::create(def, s, box);
  ASSERT_TRUE(w);
  for (int round = 0; round < 5; ++round) {
    ASSERT_TRUE(w->step(400));
    const auto& p = w->particles();
    std::set<std::pair<std::uint32_t, std::uint32_t>> oracle, engine;
    std::vector<PairKey> keys;
    find_pairs_brute_force(p.x, p.r, 0.0, keys);
    for (PairKey k : keys) oracle.insert({key_i(k), key_j(k)});
    w->for_each_contact([&](const ContactView& c) {
      if (!c.is_wall) engine.insert({c.a, c.b});
    });
    EXPECT_EQ(engine, oracle) << "round " << round;
  }
  EXPECT_GT(w->profile().pair_rebuilds, 2u);
}
