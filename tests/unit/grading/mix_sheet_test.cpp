// Lab mix sheet: dry mass against a hand calculation, fractions summing to the total.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "grading/mix_sheet.hpp"

namespace gg = grainlab::grading;

// The study's specimen, 100 mm × 200 mm, Hostun sand Cu = 1.1 at e0 = 0.764 (its Table 1),
// G_s = 2.65: V = π/4·0.1²·0.2 = 1.5707963e-3 m³, M = 2650·V/1.764 = 4.162610/1.764 = 2.359756 kg (by hand).
TEST(GradingMixSheet, DryMassByHand) {
  auto c = gg::GradingCurve::from_points({0.9e-3 / 1.1, 0.9e-3 * 1.1}, {0, 1});
  ASSERT_TRUE(c.has_value());
  gg::MixDef def;
  def.e = 0.764;
  def.gs = 2.65;
  auto m = gg::make_mix_sheet(*c, def);
  ASSERT_TRUE(m.has_value()) << m.error().message;
  EXPECT_NEAR(m->volume_m3, 1.5707963e-3, 1e-10);
  EXPECT_NEAR(m->dry_mass_kg, 2.359756, 1e-6);
  EXPECT_NEAR(m->solid_volume_m3 * (1 + 0.764), m->volume_m3, 1e-15);
}

// Log-linear 0.1–10 mm on the R10 sieves 0.1, 0.125, …, 10: each R10 step is 1/10 decade, so
// every fraction holds 1/20 of the mass (two decades); 20 fractions summing to the total.
TEST(GradingMixSheet, FractionsSumToTotalAndMatchLogLinearShares) {
  auto c = gg::GradingCurve::from_points({0.1e-3, 10e-3}, {0, 1});
  ASSERT_TRUE(c.has_value());
  gg::MixDef def;
  def.dr = 0.42;
  def.e_max = 0.8;
  def.e_min = 0.5;
  def.gs = 2.5;
  auto m = gg::make_mix_sheet(*c, def);
  ASSERT_TRUE(m.has_value()) << m.error().message;
  EXPECT_NEAR(m->void_ratio, 0.8 - 0.42 * 0.3, 1e-15);
  EXPECT_NEAR(m->dry_mass_kg, 2500.0 * std::numbers::pi / 4 * 0.01 * 0.2 / (1 + 0.674), 1e-12);
  ASSERT_EQ(m->fractions.size(), 20u);
  double sum = 0;
  for (const auto& f : m->fractions) {
    sum += f.mass_kg;
    // R10 sieve sizes are rounded (3.15, 6.3, 1.25 ...): share = log10(hi/lo)/2 exactly.
    EXPECT_NEAR(f.mass_fraction, std::log10(f.d_hi_m / f.d_lo_m) / 2.0, 1e-12);
    EXPECT_NEAR(f.mass_fraction, 0.05, 0.004);  // 1.25–1.6: 0.0536
  }
  EXPECT_NEAR(sum, m->dry_mass_kg, 1e-12);
  EXPECT_NEAR(m->fractions.front().d_lo_m, 0.1e-3, 1e-15);
  EXPECT_NEAR(m->fractions.front().d_hi_m, 0.125e-3, 1e-15);
}

// A curve that does not start or end on a sieve: the bracketing sieves take the ends
// (Cu = 1.1: 0.818–0.99 mm lies within the 0.8–1 mm fraction only).
TEST(GradingMixSheet, BracketingSievesAndUserSieves) {
  auto c = gg::GradingCurve::from_points({0.9e-3 / 1.1, 0.9e-3 * 1.1}, {0, 1});
  ASSERT_TRUE(c.has_value());
  gg::MixDef def;
  def.e = 0.66;
  auto m = gg::make_mix_sheet(*c, def);
  ASSERT_TRUE(m.has_value());
  ASSERT_EQ(m->fractions.size(), 1u);
  EXPECT_NEAR(m->fractions[0].d_lo_m, 0.8e-3, 1e-15);
  EXPECT_NEAR(m->fractions[0].d_hi_m, 1.0e-3, 1e-15);
  EXPECT_NEAR(m->fractions[0].mass_kg, m->dry_mass_kg, 1e-15);
  def.sieves_m = {0.85e-3, 0.9e-3, 0.95e-3};
  m = gg::make_mix_sheet(*c, def);
  ASSERT_TRUE(m.has_value());
  ASSERT_EQ(m->fractions.size(), 4u);  // pan–0.85, 0.85–0.9, 0.9–0.95, 0.95–top
  EXPECT_NEAR(m->fractions[1].mass_fraction, c->passing_at(0.9e-3) - c->passing_at(0.85e-3), 1e-15);
  double s = 0;
  for (const auto& f : m->fractions) s += f.mass_fraction;
  EXPECT_NEAR(s, 1.0, 1e-12);
}

TEST(GradingMixSheet, RejectsBadInput) {
  auto c = gg::GradingCurve::from_points({0.5e-3, 1e-3}, {0, 1});
  ASSERT_TRUE(c.has_value());
  gg::MixDef def;  // neither e nor D_r
  EXPECT_FALSE(gg::make_mix_sheet(*c, def).has_value());
  def.dr = 42;  // percent instead of fraction
  def.e_max = 0.8;
  def.e_min = 0.5;
  auto r = gg::make_mix_sheet(*c, def);
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("0.42 for 42 %"), std::string::npos);
  def.dr = 0.4;
  def.e_min = 0.9;
  EXPECT_FALSE(gg::make_mix_sheet(*c, def).has_value());
}
