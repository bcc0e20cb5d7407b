// The rest check and the relaxation at constant volume (control/rest.hpp) on lattices pressed by
// the walls, whose equilibria are known by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "control/rest.hpp"

namespace gd = grainlab::dem;

namespace {
// A simple cubic lattice of n³ equal spheres pressed by the six walls: overlap δ between
// neighbours, δ_w at the walls (both laws have the same k_n). With δ_w = δ every force cancels:
// an exact static equilibrium at σ = n²·k_n·δ/L². With δ_w ≠ δ the rows are springs in series
// between fixed walls and settle at one overlap δ_eq = (2δ_w + (n − 1)δ)/(n + 1) everywhere.
gd::World pressed_lattice(int n, double r, double delta, double delta_wall, double mu) {
  gd::WorldDef def;
  def.particle_law = gd::with_friction(gd::default_contact_law(), mu);
  def.local_damping = 0.628;
  const double pitch = 2 * r - delta;
  gd::WallBox box;
  box.lo = {0, 0, 0};
  const double L = 2 * (r - delta_wall) + (n - 1) * pitch;
  box.hi = {L, L, L};
  std::vector<gd::SphereInit> s;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        s.push_back({{r - delta_wall + i * pitch, r - delta_wall + j * pitch, r - delta_wall + k * pitch}, r, 2500.0});
  auto w = gd::World::create(def, s, box);
  EXPECT_TRUE(w) << (w ? "" : w.error().message);
  EXPECT_TRUE(w->step());  // one force evaluation, so that the walls carry their forces
  return std::move(w).value();
}
}  // namespace

TEST(RestCheck, ExactEquilibriumKeepsItsStressAndTheSpecimenIsNotTouched) {
  const int n = 4;
  const double r = 0.45e-3, delta = 1e-7, kn = 3.0e7;
  gd::World w = pressed_lattice(n, r, delta, delta, 0.453);
  const std::uint64_t before = w.state_hash();
  auto rc = grainlab::control::check_rest_at_constant_volume(w, 10);
  ASSERT_TRUE(rc) << rc.error().message;
  EXPECT_EQ(w.state_hash(), before);
  const double L = w.walls().length(0);
  EXPECT_NEAR(rc->p_start / (n * n * kn * delta / (L * L)), 1.0, 1e-6);
  EXPECT_LT(std::abs(rc->relaxation), 1e-9);  // round-off only
  EXPECT_EQ(rc->sliding_end, 0.0);
  // 10 inertial times d̄·sqrt(ρ/σ), in steps.
  const double t_i = 2 * r * std::sqrt(2500.0 / rc->p_start);
  EXPECT_NEAR(static_cast<double>(rc->steps), std::ceil(10 * t_i / w.time_step()), 1.0);
  EXPECT_FALSE(grainlab::control::check_rest_at_constant_volume(w, 0));
}

TEST(RestCheck, ALatticeOverPressedAtItsWallsRelaxesToTheSeriesSpringEquilibrium) {
  // Wall overlaps twice the inner ones: held at constant volume the rows even out, and the wall
  // stress falls by 1 − δ_eq/δ_w = 1 − (n + 3)/(2(n + 1)) = 0.3 for n = 4.
  const int n = 4;
  const double r = 0.45e-3, delta = 1e-7;
  gd::World w = pressed_lattice(n, r, delta, 2 * delta, 0.453);
  auto rc = grainlab::control::check_rest_at_constant_volume(w, 10);
  ASSERT_TRUE(rc) << rc.error().message;
  EXPECT_NEAR(rc->relaxation, 1.0 - (n + 3.0) / (2.0 * (n + 1.0)), 1e-6);
}

TEST(Relaxation, TheLowDampingHoldReachesTheSameEquilibriumInPlaceAndRestoresTheDamping) {
  // The over-pressed lattice of the test above, relaxed in place with α = 0.1 instead of its
  // own: the equilibrium a hold reaches does not depend on the damping (only how fast), the
  // world is left in it, and its damping is its own again.
  const int n = 4;
  const double r = 0.45e-3, delta = 1e-7;
  gd::World w = pressed_lattice(n, r, delta, 2 * delta, 0.453);
  ASSERT_TRUE(w.set_local_damping(0.628));
  auto rx = grainlab::control::relax_at_constant_volume(w, 10, 0.1);
  ASSERT_TRUE(rx) << rx.error().message;
  EXPECT_NEAR(rx->relaxation, 1.0 - (n + 3.0) / (2.0 * (n + 1.0)), 1e-4);
  EXPECT_DOUBLE_EQ(w.def().local_damping, 0.628);
  // In place: a rest check of the relaxed world finds it at rest.
  auto rc = grainlab::control::check_rest_at_constant_volume(w, 10);
  ASSERT_TRUE(rc) << rc.error().message;
  EXPECT_LT(std::abs(rc->relaxation), 1e-6);
  EXPECT_FALSE(grainlab::control::relax_at_constant_volume(w, 10, 1.0));  // damping outside [0, 1)
  EXPECT_DOUBLE_EQ(w.def().local_damping, 0.628);
}
