#include <gtest/gtest.h>

#include <cmath>

#include "analysis/fit.hpp"
#include "core/rng.hpp"

namespace grainlab::analysis {
namespace {

const std::vector<double> cus = {1.1, 1.4, 2.5, 5.0, 10.0, 20.0};  // the study's gradings

TEST(ExpFit, RecoversKnownParameters) {
  const double a = 250, b = 900, c = 0.45;
  std::vector<double> y;
  for (double x : cus) y.push_back(a + b * std::exp(-c * x));
  auto f = fit_exponential(cus, y);
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_NEAR(f->a, a, 1e-6 * a);
  EXPECT_NEAR(f->b, b, 1e-6 * b);
  EXPECT_NEAR(f->c, c, 1e-6 * c);
  EXPECT_NEAR(f->r2, 1.0, 1e-12);
  EXPECT_GE(f->lm_status, 1);
}

TEST(ExpFit, RecoversDecreasingVoidRatioTrend) {
  // e_max-like: 0.55 + 0.45·exp(−0.35·Cu); three points are an exact fit.
  std::vector<double> x = {1.1, 5.0, 20.0}, y;
  for (double v : x) y.push_back(0.55 + 0.45 * std::exp(-0.35 * v));
  auto f = fit_exponential(x, y);
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->a, 0.55, 1e-6);
  EXPECT_NEAR(f->b, 0.45, 1e-6);
  EXPECT_NEAR(f->c, 0.35, 1e-6);
}

TEST(ExpFit, NoisyDataGivesCloseParametersAndRSquaredBelowOne) {
  Rng rng(7);
  std::vector<double> x, y;
  for (int k = 0; k < 40; ++k) {
    const double v = 1.0 + 19.0 * k / 39.0;
    x.push_back(v);
    y.push_back(100 + 400 * std::exp(-0.3 * v) + 2.0 * rng.normal());
  }
  auto f = fit_exponential(x, y);
  ASSERT_TRUE(f);
  // Noise of 2 (0.5 % of the range): parameters within a few %, R² close to but below 1.
  EXPECT_NEAR(f->a, 100, 3);
  EXPECT_NEAR(f->b, 400, 12);
  EXPECT_NEAR(f->c, 0.3, 0.015);
  EXPECT_LT(f->r2, 1.0);
  EXPECT_GT(f->r2, 0.99);
  EXPECT_NEAR(f->rmse, 2.0, 0.6);
}

TEST(ExpFit, NeedsThreeDistinctPoints) {
  EXPECT_FALSE(fit_exponential({1, 2}, {3, 4}));
  EXPECT_FALSE(fit_exponential({1, 1, 2}, {3, 4, 5}));
  EXPECT_FALSE(fit_exponential({1, 2, 3}, {3, NAN, 5}));
}

TEST(RelativeDensity, Definition) {
  auto d = relative_density(0.674, 0.8, 0.5);
  ASSERT_TRUE(d);
  EXPECT_NEAR(*d, 0.42, 1e-12);
  EXPECT_FALSE(relative_density(0.6, 0.5, 0.8));
}

}  // namespace
TEST(FitVerdict, SaysWhenAFitSaysNothing) {
  // Four gradings on a decaying curve: ok. The same three: exact through three points.
  const std::vector<double> cu4{1.1, 1.4, 2.5, 5.0}, cu3{1.1, 1.4, 2.5};
  auto y = [](double c) { return 50.0 + 200.0 * std::exp(-0.8 * c); };
  std::vector<double> y4, y3;
  for (double c : cu4) y4.push_back(y(c));
  for (double c : cu3) y3.push_back(y(c));
  auto f4 = fit_exponential(cu4, y4);
  ASSERT_TRUE(f4);
  EXPECT_EQ(fit_verdict(*f4, cu4), "ok");
  auto f3 = fit_exponential(cu3, y3);
  ASSERT_TRUE(f3);
  EXPECT_EQ(fit_verdict(*f3, cu3), "not meaningful: 3 distinct Cu for 3 parameters");
  // Rising with Cu: c <= 0, whatever R².
  std::vector<double> up;
  for (double c : cu4) up.push_back(100.0 + 10.0 * c * c);
  auto fu = fit_exponential(cu4, up);
  ASSERT_TRUE(fu);
  if (fu->c <= 0) EXPECT_EQ(fit_verdict(*fu, cu4), "not meaningful: c <= 0 (no decay with Cu)");
  ExpFit poor = *f4;
  poor.r2 = 0.5;
  EXPECT_EQ(fit_verdict(poor, cu4), "poor: R2 = 0.500 < 0.80");
  ExpFit negative = *f4;
  negative.c = -0.1;
  EXPECT_EQ(fit_verdict(negative, cu4), "not meaningful: c <= 0 (no decay with Cu)");
}

TEST(FitVerdict, SeedsOfOneGradingAreOneCuNotAPointEach) {
  // Realised Cu of three seeds of the Cu 1.1 grading differ in the third decimal: one grading,
  // so no fit (it would otherwise pass a trend through scatter, with c ~ 1e9).
  const std::vector<double> seeds{1.098, 1.101, 1.103};
  EXPECT_EQ(distinct_cu(seeds), 1u);
  auto f = fit_exponential(seeds, {128.8, 142.1, 155.5});
  ASSERT_FALSE(f);
  EXPECT_NE(f.error().message.find("got 1"), std::string::npos) << f.error().message;
  // Two seeds each of three gradings: three Cu, so a fit exists but says nothing (3 parameters).
  const std::vector<double> three{1.099, 1.102, 1.41, 1.39, 2.52, 2.49};
  EXPECT_EQ(distinct_cu(three), 3u);
  auto f3 = fit_exponential(three, {120, 130, 90, 100, 60, 70});
  ASSERT_TRUE(f3);
  EXPECT_EQ(fit_verdict(*f3, three), "not meaningful: 3 distinct Cu for 3 parameters");
  // 2 % apart is still one grading; 3 % apart is two.
  EXPECT_EQ(distinct_cu({2.5, 2.549}), 1u);
  EXPECT_EQ(distinct_cu({2.5, 2.575}), 2u);
}

}  // namespace grainlab::analysis
