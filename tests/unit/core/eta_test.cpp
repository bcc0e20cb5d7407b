#include <gtest/gtest.h>

#include <cmath>

#include "core/eta.hpp"

using namespace grainlab;

TEST(FormatDuration, SecondsMinutesHoursAndUnknown) {
  EXPECT_EQ(format_duration(4.6), "5s");
  EXPECT_EQ(format_duration(125), "2m05s");
  EXPECT_EQ(format_duration(59.6), "1m00s");  // rounded before the unit is chosen
  EXPECT_EQ(format_duration(3720), "1h02m");
  EXPECT_EQ(format_duration(-1), "?");
  EXPECT_EQ(format_duration(std::nan("")), "?");
}

// A servo error that falls as r(s) = r0·exp(−s/τ) reaches its goal (r = 1) at s* = τ·ln r0: the
// trend estimate is exact for it, at any sample, and the bound is the steps left to the cap at
// the rate so far.
TEST(PhaseEta, ExponentialConvergenceGivesTheExactTimeLeft) {
  const double r0 = 10, tau = 1000, s_per_step = 1e-3;
  PhaseEta eta(1'000'000);
  for (std::uint64_t s = 100; s <= 1000; s += 100) eta.update(s, s * s_per_step, {r0 * std::exp(-static_cast<double>(s) / tau)});
  const double s_star = tau * std::log(r0);
  EXPECT_NEAR(eta.estimate_s(), (s_star - 1000) * s_per_step, 1e-9);
  EXPECT_NEAR(eta.bound_s(), (1'000'000 - 1000) * s_per_step, 1e-9);
  EXPECT_EQ(eta.text(), "ETA ~1s (cap in 16m39s)");
}

TEST(PhaseEta, TheSlowestMeasureDecidesAndOnesAtTheirGoalAreIgnored) {
  PhaseEta eta(1'000'000);
  for (std::uint64_t s = 100; s <= 1000; s += 100)
    eta.update(s, s * 1e-3, {10 * std::exp(-static_cast<double>(s) / 1000.0), 100 * std::exp(-static_cast<double>(s) / 1000.0), 0.5});
  EXPECT_NEAR(eta.estimate_s(), (1000 * std::log(100.0) - 1000) * 1e-3, 1e-9);
}

TEST(PhaseEta, NoEstimateWhileAMeasureIsNotFallingOnlyTheBound) {
  PhaseEta eta(10'000);
  for (std::uint64_t s = 100; s <= 1000; s += 100) eta.update(s, s * 2e-3, {10 * std::exp(-static_cast<double>(s) / 1000.0), 2 + s * 1e-3});
  EXPECT_LT(eta.estimate_s(), 0);
  EXPECT_NEAR(eta.bound_s(), 9000 * 2e-3, 1e-9);
  EXPECT_EQ(eta.text(), "ETA ≤ 18s (cap; not converging yet)");
}

TEST(PhaseEta, TheEstimateNeverExceedsTheCap) {
  PhaseEta eta(1500);  // the goal (s* = 2303) lies beyond the cap
  for (std::uint64_t s = 100; s <= 1000; s += 100) eta.update(s, s * 1e-3, {10 * std::exp(-static_cast<double>(s) / 1000.0)});
  EXPECT_NEAR(eta.estimate_s(), 0.5, 1e-9);
  EXPECT_NEAR(eta.bound_s(), 0.5, 1e-9);
}

TEST(PhaseEta, AFallingStepCountStartsANewPhaseAndUnknownBeforeARate) {
  PhaseEta eta(1'000'000);
  EXPECT_EQ(eta.text(), "ETA ?");
  for (std::uint64_t s = 100; s <= 1000; s += 100) eta.update(s, s * 1e-3, {10 * std::exp(-static_cast<double>(s) / 1000.0)});
  ASSERT_GT(eta.estimate_s(), 0);
  eta.update(100, 0.1, {10.0});  // a second consolidation through the same callback
  EXPECT_LT(eta.estimate_s(), 0);  // one sample: no trend yet
  EXPECT_NEAR(eta.bound_s(), (1'000'000 - 100) * 1e-3, 1e-9);
}
