// The scales the servo phases are judged by: the inertial time d̄·sqrt(ρ/σ), the settle watch
// and the volumetric creep rate, against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "control/stop_rules.hpp"

using namespace grainlab;
using namespace grainlab::control;

TEST(StopRules, CreepRateIsMinusDeOverOnePlusETimesTime) {
  const double dt = 1e-8;
  // e falls linearly by 1e-6 per 1000 steps from 0.6: over a 20 000-step window the rate is
  // −Δe/((1 + e_start)·Δt) with e_start the void ratio at the window's start.
  std::vector<std::pair<std::uint64_t, double>> trace;
  for (std::uint64_t s = 0; s <= 100000; s += 1000) trace.emplace_back(s, 0.6 - 1e-9 * static_cast<double>(s));
  const double e_start = 0.6 - 1e-9 * 80000;
  EXPECT_NEAR(creep_rate(trace, 20000, dt).per_s, 2e-5 / ((1 + e_start) * 20000 * dt), 1e-12);
  EXPECT_EQ(creep_rate(trace, 20000, dt).steps, 20000u);
  EXPECT_EQ(creep_rate(trace, 20500, dt).steps, 21000u);  // the first point at least a window back
  // A window longer than the trace takes the whole trace.
  EXPECT_NEAR(creep_rate(trace, 1'000'000, dt).per_s, 1e-4 / (1.6 * 100000 * dt), 1e-12);
  EXPECT_EQ(creep_rate(trace, 1'000'000, dt).steps, 100000u);
  // Swelling is negative; at rest, zero; one point, zero.
  for (auto& [s, e] : trace) e = 0.6 + 1e-9 * static_cast<double>(s);
  EXPECT_LT(creep_rate(trace, 20000, dt).per_s, 0);
  for (auto& [s, e] : trace) e = 0.6;
  EXPECT_EQ(creep_rate(trace, 20000, dt).per_s, 0);
  EXPECT_EQ(creep_rate(std::span(trace).first(1), 20000, dt).per_s, 0);
}

TEST(StopRules, SettleWatchComparesWholeWindows) {
  SettleWatch off(0, 1e-5, 0.6);
  EXPECT_FALSE(off.settled(1'000'000, 0.6, true));
  SettleWatch w(1000, 1e-5, 0.6);
  EXPECT_FALSE(w.settled(500, 0.6, true));          // window not yet full
  EXPECT_FALSE(w.settled(1000, 0.59995, true));     // moved 5e-5: a new window starts here
  EXPECT_FALSE(w.settled(1500, 0.59995, true));
  EXPECT_FALSE(w.settled(2000, 0.599945, false));   // still within 1e-5 but off target: restart
  EXPECT_TRUE(w.settled(3000, 0.599941, true));     // 4e-6 over the window, on target
  SettleWatch exact(1000, 1e-5, 0.6);
  EXPECT_FALSE(exact.settled(999, 0.6, true));      // one step short of a window
  EXPECT_TRUE(exact.settled(1000, 0.6, true));      // a full window, steady: settled right there
}
