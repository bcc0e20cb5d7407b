// SPEC §8 results on synthetic curves with analytic answers.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "analysis/results.hpp"
#include "analysis/results_json.hpp"
#include "synthetic.hpp"

namespace grainlab::analysis {
namespace {
using testing::bisect;
using testing::hump;
using testing::sample;
using testing::with_noise;

constexpr double kPa = 1e3;
constexpr double p0 = 400 * kPa;

// Undrained loose-like curve: a first local peak of q near ε_p, softening, then a rise.
// q = A·hump(ε/ε_p) + B·ε²; the first local peak solves dq/dε = 0 (bisection oracle).
constexpr double A = 300 * kPa, B = 1e4 * kPa, eps_p = 0.015;
double q_loose(double e) { return A * hump(e / eps_p) + B * e * e; }
double dq_loose(double e) { return A / eps_p * std::exp(1 - e / eps_p) * (1 - e / eps_p) + 2 * B * e; }
double first_peak_oracle() { return bisect(dq_loose, eps_p, 3 * eps_p); }
// p' falls to 0.6·p'0 at ε_m = 3 % and recovers (contractive → dilative).
constexpr double eps_m = 0.03;
double p_path(double e) { return p0 * (1 - 0.4 * hump(e / eps_m)); }
double zero(double) { return 0.0; }

TestCurve loose_undrained(double deps = 1e-4) {
  return sample(q_loose, p_path, zero, 0.20, deps, Loading::Undrained);
}

TEST(PhaseTransformation, KnownMinimumOfP) {
  const TestCurve c = loose_undrained();
  const auto pt = phase_transformation(c);
  ASSERT_EQ(pt.kind, PtKind::Found);
  // Minimum of p0(1 − 0.4·x·e^(1−x)) at x = 1: ε = 3 %, p' = 0.6·p'0. Tolerance: a few samples
  // (the smoothing window is 0.5 % wide; its bias on this curve is below 3e-4 strain).
  EXPECT_NEAR(pt.point.eps_a, eps_m, 3e-4);
  // Reported values are smoothed (moving linear fit over 0.5 %): bias p''·h²/6 ≈ 0.05 % of p'0.
  EXPECT_NEAR(pt.point.p, 0.6 * p0, 1e-3 * p0);
  EXPECT_NEAR(pt.point.q, q_loose(pt.point.eps_a), 0.005 * A);
  EXPECT_NEAR(pt.p_min_ratio, 0.6, 1e-6);
}

TEST(PhaseTransformation, NoneLiquefiedAndNotReached) {
  // Drained path p' = p'0 + q/3 never decreases.
  auto rising = sample([](double e) { return 1e6 * e; }, [](double e) { return p0 + 1e6 * e / 3; }, zero, 0.2, 1e-3,
                       Loading::Drained);
  EXPECT_EQ(phase_transformation(rising).kind, PtKind::None);
  // A dilative undrained start that steepens: p' = p'0 + a·ε + b·ε². The local fit at ε = 0 (three
  // readings 0, h, 2h) extrapolates below p'0 by b·h²/3 (4 % here), but no reading is below p'0.
  auto steepening = sample([](double e) { return 1e10 * e * e; }, [](double e) { return p0 + 2e8 * e + 5e10 * e * e; },
                           zero, 0.2, 1e-3, Loading::Undrained);
  ASSERT_LT(local_linear_fit(steepening.eps_a, steepening.p, 0.0025).value[0], 0.998 * p0);  // the trap
  EXPECT_EQ(phase_transformation(steepening).kind, PtKind::None);
  // p' falls to 0.5 % of p'0: liquefied (SPEC: below 1 %).
  auto liq = sample([](double e) { return 1e5 * e; },
                    [](double e) { return p0 * std::max(0.005, 1 - 10 * e); }, zero, 0.2, 1e-3, Loading::Undrained);
  const auto l = phase_transformation(liq);
  EXPECT_EQ(l.kind, PtKind::Liquefied);
  EXPECT_NEAR(l.p_min_ratio, 0.005, 1e-12);
  // p' still falling at the end: no phase transformation inside the test.
  auto falling = sample([](double e) { return 1e5 * e; }, [](double e) { return p0 * (1 - 2 * e); }, zero, 0.2, 1e-3,
                        Loading::Undrained);
  EXPECT_EQ(phase_transformation(falling).kind, PtKind::NotReached);
}

TEST(Peaks, GlobalAndFirstLocalPeak) {
  const TestCurve c = loose_undrained();
  auto r = analyze(c);
  ASSERT_TRUE(r) << r.error().message;
  // q rises again to its maximum at the end (B·0.04 = 400 kPa > A).
  EXPECT_EQ(r->peak.index, c.size() - 1);
  EXPECT_NEAR(r->peak.q, q_loose(0.2), 1e-9 * A);
  ASSERT_TRUE(r->first_peak.found);
  const double e1 = first_peak_oracle();
  EXPECT_NEAR(r->first_peak.point.eps_a, e1, 2e-4);
  EXPECT_NEAR(r->first_peak.point.q, q_loose(e1), 0.005 * A);  // smoothed value: within 0.5 %
}

TEST(Peaks, SinglePeakCurve) {
  // q = A·hump(ε/ε_p): peak A at ε_p exactly, then softening to the end.
  auto c = sample([](double e) { return A * hump(e / eps_p); }, p_path, zero, 0.1, 1e-4, Loading::Undrained);
  auto r = analyze(c);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->peak.eps_a, eps_p, 1e-4);
  EXPECT_NEAR(r->peak.q, A, 1e-6 * A);
  ASSERT_TRUE(r->first_peak.found);
  EXPECT_NEAR(r->first_peak.point.eps_a, eps_p, 2e-4);
  EXPECT_FALSE(r->q_s.reached);  // ends at 10 %
}

TEST(QS, InterpolatedAtTwentyPercent) {
  // Points every 0.7 % so that 20 % falls between two samples; q linear → exact.
  auto c = sample([](double e) { return 2e6 * e + 1e4; }, [](double) { return p0; }, zero, 0.21, 0.007,
                  Loading::Undrained);
  auto r = analyze(c);
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->q_s.reached);
  EXPECT_NEAR(r->q_s.q, 2e6 * 0.2 + 1e4, 1e-6);
}

TEST(SecondOrderWork, HandComputedIncrements) {
  // Drained increment: dp' = 10 kPa, dq = 30 kPa, dε_v = 0.001, dε_a = 0.002 → dε_d = 0.002 − 0.001/3.
  TestCurve c;
  c.loading = Loading::Drained;
  c.eps_a = {0, 0.002, 0.003};
  c.eps_v = {0, 0.001, 0.001};
  c.q = {0, 30 * kPa, 25 * kPa};  // second increment undrained-like: dq = −5 kPa, dε_v = 0
  c.p = {p0, p0 + 10 * kPa, p0 + 10 * kPa};
  const auto w = second_order_work(c);
  ASSERT_EQ(w.d2w.size(), 2u);
  const double dd = 0.002 - 0.001 / 3;
  const double expect = 10 * kPa * 0.001 + 30 * kPa * dd;  // = 60 Pa
  EXPECT_NEAR(w.d2w[0], expect, 1e-9);
  EXPECT_NEAR(w.d2w[0], 60.0, 1e-9);
  EXPECT_GT(w.d2w[0], 0);
  EXPECT_NEAR(w.d2w_norm[0], expect / (std::hypot(10 * kPa, 30 * kPa) * std::hypot(0.001, dd)), 1e-12);
  // dq·dε_a with dε_v = 0: −5 kPa · 0.001 = −5 Pa, normalised −1 (dσ and dε opposite).
  EXPECT_NEAR(w.d2w[1], -5.0, 1e-9);
  EXPECT_NEAR(w.d2w_norm[1], -1.0, 1e-12);
  EXPECT_NEAR(w.eps_a[1], 0.0025, 1e-15);
}

TEST(SecondOrderWork, DrainedSofteningIsNegativeAfterThePeak) {
  // Drained: p' = p'0 + q/3, so d²W = dq·dε_a for any ε_v: negative exactly after the peak.
  auto q = [](double e) { return A * hump(e / eps_p); };
  auto c = sample(q, [&](double e) { return p0 + q(e) / 3; }, [](double e) { return 0.01 * hump(e / 0.02); }, 0.1,
                  1e-4, Loading::Drained);
  const auto w = second_order_work(c);
  for (std::size_t k = 0; k < w.d2w.size(); ++k) {
    if (w.eps_a[k] < eps_p - 1e-4) {
      EXPECT_GT(w.d2w[k], 0) << k;
    }
    if (w.eps_a[k] > eps_p + 1e-4) {
      EXPECT_LT(w.d2w[k], 0) << k;
    }
  }
}

TEST(SecondOrderWork, UndrainedSignChangesExactlyAtThePeaksOfQ) {
  // Two peaks: q = A·hump(ε/ε_p) + B·ε² has a local max near 1.5 % and a local min later;
  // add a second hump around 12 % to create a second peak.
  auto q = [](double e) { return q_loose(e) + 150 * kPa * std::exp(-std::pow((e - 0.12) / 0.01, 2)); };
  auto c = sample(q, p_path, zero, 0.2, 2e-4, Loading::Undrained);
  const auto w = second_order_work(c);
  std::vector<std::size_t> peaks, turns;
  for (std::size_t i = 1; i + 1 < c.size(); ++i)
    if (c.q[i] > c.q[i - 1] && c.q[i] > c.q[i + 1]) peaks.push_back(i);
  for (std::size_t k = 1; k < w.d2w.size(); ++k)
    if (w.d2w[k - 1] > 0 && w.d2w[k] < 0) turns.push_back(k);  // increment k starts at point k
  ASSERT_GE(peaks.size(), 2u);
  EXPECT_EQ(turns, peaks);
  // And the first of them is the analytic first peak (within one sample).
  EXPECT_NEAR(c.eps_a[turns.front()], first_peak_oracle(), 2e-4);
}

TEST(InstabilityOnset, CleanCurveGivesTheFirstPeak) {
  const auto c = loose_undrained();
  auto r = analyze(c);
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->onset.found);
  EXPECT_NEAR(r->onset.eps_a, first_peak_oracle(), 2e-4);
}

TEST(InstabilityOnset, SameOnsetWithAddedNoise) {
  const auto clean = loose_undrained();
  auto rc = analyze(clean);
  ASSERT_TRUE(rc && rc->onset.found);
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    // Noise: 1 % of the first peak on q and on p' (DEM stick-slip and lab scatter are of this order).
    const auto noisy = with_noise(clean, 0.01 * A, 0.01 * A, seed);
    auto rn = analyze(noisy);
    ASSERT_TRUE(rn);
    ASSERT_TRUE(rn->onset.found) << "seed " << seed;
    // Same onset within 0.1 % strain (the tolerance stated in docs/analysis.md).
    EXPECT_NEAR(rn->onset.eps_a, rc->onset.eps_a, 1e-3) << "seed " << seed;
    // The naive rule (first negative increment) fires at once on the noisy curve: why a rule is needed.
    std::size_t first_neg = 0;
    while (first_neg < rn->d2w.d2w.size() && rn->d2w.d2w[first_neg] >= 0) ++first_neg;
    EXPECT_LT(rn->d2w.eps_a[first_neg], 0.005) << "seed " << seed;
    // The first local peak and the phase transformation survive the noise as well.
    ASSERT_TRUE(rn->first_peak.found);
    EXPECT_NEAR(rn->first_peak.point.eps_a, rc->first_peak.point.eps_a, 1.5e-3);
    // p' has a flat minimum (a 2 %-strain shift changes it by 0.1 % of p'0, below the noise):
    // its location is known to ±3e-3 strain, its value to 1 % of p'0.
    EXPECT_NEAR(rn->pt.point.eps_a, rc->pt.point.eps_a, 3e-3);
    EXPECT_NEAR(rn->pt.point.p, rc->pt.point.p, 0.01 * p0);
  }
}

TEST(InstabilityOnset, MonotoneCurveIsNeverUnstableEvenWithNoise) {
  // Dense-like undrained response: q rises to an asymptote, p' first dips then rises.
  auto q = [](double e) { return 1000 * kPa * (1 - std::exp(-e / 0.03)) + 500 * kPa * e; };
  auto clean = sample(q, p_path, zero, 0.2, 1e-4, Loading::Undrained);
  auto rc = analyze(clean);
  ASSERT_TRUE(rc);
  EXPECT_FALSE(rc->onset.found);
  EXPECT_FALSE(rc->first_peak.found);
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    auto rn = analyze(with_noise(clean, 10 * kPa, 10 * kPa, seed));
    ASSERT_TRUE(rn);
    EXPECT_FALSE(rn->onset.found) << "seed " << seed << " at " << rn->onset.eps_a;
  }
}

TEST(InstabilityOnset, FlatCriticalStatePlateauWithNoiseIsNotAnOnset) {
  // q rises linearly to 1000 kPa at 5 % and stays exactly flat to 20 %; 1 % noise on q and p'.
  auto q = [](double e) { return 1000 * kPa * std::min(1.0, e / 0.05); };
  auto clean = sample(q, [&](double e) { return p0 + 0.3 * q(e); }, zero, 0.2, 1e-4, Loading::Undrained);
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    auto rn = analyze(with_noise(clean, 10 * kPa, 10 * kPa, seed));
    ASSERT_TRUE(rn);
    EXPECT_FALSE(rn->onset.found) << "seed " << seed << " at " << rn->onset.eps_a;
  }
}

TEST(LocalLinearFit, MatchesBruteForceRegression) {
  // Oracle: the least-squares line over the same window, computed directly (two passes).
  Rng rng(3);
  for (bool sorted : {true, false}) {
    std::vector<double> x, y;
    double e = 0;
    for (int i = 0; i < 400; ++i) {
      e += sorted ? 1e-4 * (0.5 + rng.uniform()) : 1e-4 * (rng.uniform() - 0.2);
      x.push_back(e);
      y.push_back(4e5 + 3e6 * e - 2e7 * e * e + 2e3 * rng.normal());
    }
    const double h = 0.0025;
    const LocalFit f = local_linear_fit(x, y, h);
    for (std::size_t i = 0; i < x.size(); ++i) {
      std::size_t lo = i, hi = i;
      while (lo > 0 && std::abs(x[lo - 1] - x[i]) <= h) --lo;
      while (hi + 1 < x.size() && std::abs(x[hi + 1] - x[i]) <= h) ++hi;
      ASSERT_GE(hi - lo + 1, 3u);
      double mx = 0, my = 0;
      const double m = static_cast<double>(hi - lo + 1);
      for (std::size_t j = lo; j <= hi; ++j) mx += x[j] / m, my += y[j] / m;
      double sxx = 0, sxy = 0;
      for (std::size_t j = lo; j <= hi; ++j) sxx += (x[j] - mx) * (x[j] - mx), sxy += (x[j] - mx) * (y[j] - my);
      const double b = sxy / sxx;
      double rss = 0;
      for (std::size_t j = lo; j <= hi; ++j) rss += std::pow(y[j] - my - b * (x[j] - mx), 2);
      EXPECT_NEAR(f.slope[i], b, 1e-9 * std::abs(b) + 1e-6) << i;
      EXPECT_NEAR(f.value[i], my + b * (x[i] - mx), 1e-6) << i;
      EXPECT_NEAR(f.slope_se[i], std::sqrt(rss / (m - 2) / sxx), 1e-6 * std::sqrt(rss / (m - 2) / sxx)) << i;
    }
  }
}

TEST(CharacteristicState, DrainedMaximumOfVolumetricStrain) {
  // ε_v = 0.01·hump(ε/0.04): contraction up to 4 %, dilation after.
  auto q = [](double e) { return 800 * kPa * (1 - std::exp(-e / 0.02)); };
  auto c = sample(q, [&](double e) { return p0 + q(e) / 3; }, [](double e) { return 0.01 * hump(e / 0.04); }, 0.2,
                  1e-4, Loading::Drained);
  const auto s = characteristic_state(c);
  ASSERT_EQ(s.kind, CharKind::Found);
  EXPECT_NEAR(s.point.eps_a, 0.04, 3e-4);
  auto dil = sample(q, [&](double e) { return p0 + q(e) / 3; }, [](double e) { return -0.1 * e; }, 0.2, 1e-3,
                    Loading::Drained);
  EXPECT_EQ(characteristic_state(dil).kind, CharKind::None);
  auto con = sample(q, [&](double e) { return p0 + q(e) / 3; }, [](double e) { return 0.1 * e; }, 0.2, 1e-3,
                    Loading::Drained);
  EXPECT_EQ(characteristic_state(con).kind, CharKind::NotReached);
}

TEST(CriticalState, SlopeAngleAndVoidRatio) {
  // Last part: q = M·p' with M = 1 → φ_cs = asin(3/7) = 25.377°; ε_v = 0.02 constant → e_cs known.
  const double M = 1.0, e0 = 0.66;
  auto c = sample([](double e) { return e < 0.15 ? 2e6 * e : 300 * kPa; },
                  [](double e) { return e < 0.15 ? p0 : 300 * kPa; }, [](double) { return 0.02; }, 0.2, 1e-3,
                  Loading::Drained);
  c.p0 = p0;
  c.e0 = e0;
  const auto cs = critical_state(c);
  ASSERT_TRUE(cs.valid);
  EXPECT_NEAR(cs.M, M, 1e-12);
  EXPECT_NEAR(cs.phi_cs, std::asin(3.0 / 7.0), 1e-12);
  EXPECT_NEAR(cs.phi_cs * 180 / M_PI, 25.377, 1e-3);
  EXPECT_NEAR(cs.e_cs, e0 - (1 + e0) * 0.02, 1e-12);
  EXPECT_NEAR(cs.dq_deps, 0.0, 1e-9);
}

// A window where q is still falling (or the volume still changing, drained) is no critical state:
// φ_cs is not reported (status not_reached), the window's own ratio is kept apart as M_window.
TEST(CriticalState, AWindowWhereQOrTheVolumeStillChangesIsNotACriticalState) {
  // q falls linearly by 30 % of its value over the last 2 % (slope −15 q per unit strain).
  auto falling = sample([](double e) { return 300 * kPa * (1 - 15 * (e - 0.18)); }, [](double) { return 300 * kPa; },
                        [](double) { return 0.0; }, 0.2, 1e-3, Loading::Undrained);
  const auto cf = critical_state(falling);
  ASSERT_TRUE(cf.valid);
  EXPECT_FALSE(cf.stationary);
  EXPECT_NEAR(cf.q_change, 0.30 / 0.85, 0.02);  // 30 % of the start over a mean of 0.85 of it
  const auto jf = to_json(cf);
  EXPECT_EQ(jf["status"], "not_reached");
  EXPECT_TRUE(jf["phi_cs_deg"].is_null());
  EXPECT_TRUE(jf["M_window"].is_number());
  // The same window within the 10 % bound (q falls by 5 %) is one.
  auto slow = sample([](double e) { return 300 * kPa * (1 - 2.5 * (e - 0.18)); }, [](double) { return 300 * kPa; },
                     [](double) { return 0.0; }, 0.2, 1e-3, Loading::Undrained);
  EXPECT_TRUE(critical_state(slow).stationary);
  EXPECT_EQ(to_json(critical_state(slow))["status"], "found");
  // Drained, q steady but still dilating at dε_v/dε_a = −0.2: not a critical state either.
  auto dilating = sample([](double) { return 300 * kPa; }, [](double) { return 300 * kPa; },
                         [](double e) { return -0.2 * e; }, 0.2, 1e-3, Loading::Drained);
  EXPECT_FALSE(critical_state(dilating).stationary);
  EXPECT_EQ(to_json(critical_state(dilating))["status"], "not_reached");
}

TEST(CriticalState, InteriorFromMeasurementSphereColumnsSkipsEmptyRows) {
  // q = 0.8·p' and e = 0.70 in the interior over the last 2 %; the rows a build without the
  // columns wrote (the first 50) are NaN and left out; the rows between are another state.
  std::vector<double> ea, ev, q, p, e;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k <= 200; ++k) {
    const double x = k * 1e-3;
    ea.push_back(x);
    ev.push_back(0.01);
    const bool old = k < 50, last = x >= 0.18 - 1e-12;
    p.push_back(old ? nan : 500 * kPa);
    q.push_back(old ? nan : (last ? 0.8 : 0.5) * 500 * kPa);
    e.push_back(old ? nan : (last ? 0.70 : 0.72));
  }
  const auto j = interior_critical_state_json(ea, ev, q, p, e);
  EXPECT_EQ(j["status"], "found");
  EXPECT_NEAR(j["M"].get<double>(), 0.8, 1e-12);
  EXPECT_NEAR(j["phi_cs_deg"].get<double>(), std::asin(2.4 / 6.8) * 180 / M_PI, 1e-9);
  EXPECT_NEAR(j["e_cs"].get<double>(), 0.70, 1e-12);
  EXPECT_EQ(j["n_points"].get<int>(), 20);  // rows 181–200: the window's start 0.2 − 0.02 rounds above 0.180
  EXPECT_TRUE(j.contains("source"));
  // No interior rows at all (a box too small for a measurement sphere).
  std::vector<double> none(ea.size(), nan);
  EXPECT_EQ(interior_critical_state_json(ea, ev, none, none, none)["status"], "no_measurement_sphere");
}

TEST(ResultsJson, StatusesAndNoNaN) {
  auto c = sample([](double e) { return A * hump(e / eps_p); }, [](double) { return p0; }, zero, 0.1, 1e-3,
                  Loading::Undrained);
  auto j = results_json(c);
  ASSERT_TRUE(j);
  const std::string s = j->dump();
  EXPECT_EQ(s.find("NaN"), std::string::npos);
  EXPECT_EQ((*j)["schema"], results_schema);
  EXPECT_EQ((*j)["loading"], "CIUC");
  EXPECT_TRUE((*j)["q_s"]["q_kPa"].is_null());
  EXPECT_EQ((*j)["q_s"]["status"].get<std::string>().rfind("not_reached", 0), 0u);
  EXPECT_EQ((*j)["phase_transformation"]["status"], "none");
  EXPECT_NEAR((*j)["peak"]["q_kPa"].get<double>(), 300.0, 1e-6);
  EXPECT_EQ((*j)["instability_onset"]["status"], "found");
  EXPECT_TRUE((*j)["e0"].is_null());
}

TEST(Validate, RejectsBadCurves) {
  TestCurve c;
  c.name = "t";
  c.eps_a = {0, 0.1};
  c.q = {0, 1};
  c.p = {1, 1};
  c.eps_v = {0, 0};
  EXPECT_FALSE(validate(c));
  c.eps_a.push_back(0.2), c.q.push_back(NAN), c.p.push_back(1), c.eps_v.push_back(0);
  auto v = validate(c);
  ASSERT_FALSE(v);
  EXPECT_NE(v.error().message.find("q"), std::string::npos);
}

// A finished test's results are read back from summary.json: every value to_json writes comes
// back (stresses through kPa: to an ulp), and a record written before the stationarity rule
// (no M_window, no q_change_over_window) still reads, its M from "M".
TEST(ResultsJson, ReadBackIsTheInverseOfToJsonAndReadsOlderRecords) {
  auto r = analyze(loose_undrained());
  ASSERT_TRUE(r) << r.error().message;
  const auto j = to_json(*r);
  auto back = results_from_json(j, "summary.json: results");
  ASSERT_TRUE(back) << back.error().message;
  // Everything but the second-order-work summary, whose series the record does not hold.
  auto again = to_json(*back), expected = j;
  again.erase("second_order_work");
  expected.erase("second_order_work");
  EXPECT_EQ(again.dump(), expected.dump());
  EXPECT_EQ(back->pt.kind, r->pt.kind);
  EXPECT_NEAR(back->pt.point.q, r->pt.point.q, 1e-12 * std::abs(r->pt.point.q));
  EXPECT_EQ(back->critical.M, r->critical.M);
  auto old = j;
  old["critical_state"].erase("M_window");
  old["critical_state"].erase("q_change_over_window");
  old["critical_state"]["M"] = r->critical.M;
  auto back_old = results_from_json(old, "old summary.json: results");
  ASSERT_TRUE(back_old) << back_old.error().message;
  EXPECT_EQ(back_old->critical.M, r->critical.M);
  EXPECT_TRUE(std::isnan(back_old->critical.q_change));
  // A record that is not one is named, with the key.
  auto bad = results_from_json(nlohmann::json{{"schema", "grainlab.results/1"}}, "x.json: results");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("x.json: results: not a results object"), std::string::npos);
}

}  // namespace
}  // namespace grainlab::analysis
