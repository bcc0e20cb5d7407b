// The growth to stress (control/growth.hpp): its inertial-number cap and its arrest at a void
// ratio, on small loose clouds (placed by packing::place_randomly, the one placement there is).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>
#include <vector>

#include "control/growth.hpp"
#include "packing/random_placement.hpp"
#include "support/loose_cloud.hpp"

namespace gp = grainlab::packing;
namespace gd = grainlab::dem;

namespace {

gd::World small_world(std::size_t n, std::uint64_t seed) { return grainlab::test::loose_cloud_world(n, seed); }

}  // namespace

TEST(Growth, CappedGrowthIsNotStoppedByImpactsAtLowStress) {
  auto grown_solid_fraction = [](double inertial_number) {
    gd::World w = small_world(200, 5);
    EXPECT_TRUE(w.set_particle_law(gd::with_friction(gd::default_contact_law(), 0.0)));
    grainlab::control::GrowthDef g;
    g.target_stress = 50e3;
    g.inertial_number = inertial_number;
    EXPECT_TRUE(grainlab::control::grow_to_stress(w, g));
    const auto m = w.measure();
    std::printf("I cap %g: solid fraction after growth %.4f, Z %.2f\n", inertial_number,
                m.solid_volume / m.box_volume, m.coordination);
    return m.solid_volume / m.box_volume;
  };
  const double capped = grown_solid_fraction(1e-3), uncapped = grown_solid_fraction(0.0);
  EXPECT_GT(capped, uncapped + 0.05);  // measured: 0.530 against 0.466
}

// A growth arrested at a void ratio stops at the first check at or below it, below its target
// stress (the cloud starts at e = 3 and would grow on to e ≈ 1 to carry 400 kPa; at e = 1.5 the
// wall stress is only the impacts of a gas, 83 kPa measured).
TEST(Growth, StopsAtTheRequestedVoidRatio) {
  gd::World w = small_world(200, 7);
  grainlab::control::GrowthDef g;
  g.target_stress = 400e3;
  g.stop_void_ratio = 1.5;
  ASSERT_TRUE(grainlab::control::grow_to_stress(w, g));
  const auto m = w.measure();
  EXPECT_LE(m.void_ratio, 1.5);
  // Between checks (100 steps at max_rate 2e-5) 1 + e shrinks by 1 − (1 + 2e-5)^-300 ≈ 0.6 %.
  EXPECT_GT(m.void_ratio, 1.5 - 2.5 * 0.006 * 1.01);
  EXPECT_LT(m.wall_stress.x, 0.5 * g.target_stress);
}
