// The misfit (calibration/misfit.hpp) against analytic values: identical curves give 0, a known
// offset gives the known normalised distance, interpolation on the grid is exact for linear
// pieces, a lab curve shorter than the grid is refused.
#include <gtest/gtest.h>

#include <cmath>

#include "calibration/misfit.hpp"

namespace grainlab::calibration {
namespace {

analysis::TestCurve make_curve(int n, double eps_end, double (*q)(double), double (*ev)(double), double (*p)(double)) {
  analysis::TestCurve c;
  for (int k = 0; k < n; ++k) {
    const double e = eps_end * k / (n - 1);
    c.eps_a.push_back(e);
    c.q.push_back(q(e));
    c.eps_v.push_back(ev(e));
    c.p.push_back(p(e));
  }
  return c;
}

double q_lin(double e) { return 2e7 * e; }                 // q = 20 MPa · ε
double ev_lin(double e) { return 0.5 * e; }
double p_lin(double e) { return 400e3 + 2e7 * e / 3; }     // drained path slope 3

TEST(StrainGrid, ValuesAndValidation) {
  StrainGrid g{0.0, 0.02, 5};
  ASSERT_TRUE(g.validate());
  const auto v = g.values();
  ASSERT_EQ(v.size(), 5u);
  EXPECT_DOUBLE_EQ(v[1], 0.005);
  EXPECT_EQ(v.back(), 0.02);
  EXPECT_FALSE((StrainGrid{0.02, 0.01, 5}.validate()));
  EXPECT_FALSE((StrainGrid{0.0, 0.01, 1}.validate()));
}

TEST(Resample, LinearPiecesAreInterpolatedExactly) {
  // Lab points at uneven strains; q linear between them, so the grid values are exact.
  analysis::TestCurve c;
  const double es[] = {0.0, 0.0013, 0.0041, 0.0100, 0.0177, 0.0250};
  for (double e : es) {
    c.eps_a.push_back(e);
    c.q.push_back(q_lin(e));
    c.eps_v.push_back(ev_lin(e));
    c.p.push_back(p_lin(e));
  }
  auto g = resample(c, {0.0, 0.02, 11}, "lab");
  ASSERT_TRUE(g) << g.error().message;
  for (std::size_t k = 0; k < g->eps_a.size(); ++k) {
    EXPECT_NEAR(g->q[k], q_lin(g->eps_a[k]), 1e-6);
    EXPECT_NEAR(g->eps_v[k], ev_lin(g->eps_a[k]), 1e-15);
    EXPECT_NEAR(g->p[k], p_lin(g->eps_a[k]), 1e-6);
  }
  // A kink: q = 0 up to 0.01, then rises; the grid point 0.012 lies on the second piece.
  analysis::TestCurve k = c;
  k.q = {0, 0, 0, 0, 7.7e3, 15e3};
  auto gk = resample(k, {0.0, 0.02, 11}, "lab");
  ASSERT_TRUE(gk);
  EXPECT_NEAR(gk->q[6], 7.7e3 * (0.012 - 0.01) / (0.0177 - 0.01), 1e-9);
}

TEST(Resample, ShorterThanTheGridIsAnError) {
  auto c = make_curve(11, 0.01, q_lin, ev_lin, p_lin);
  auto g = resample(c, {0.0, 0.02, 11}, "drained.csv");
  ASSERT_FALSE(g);
  EXPECT_NE(g.error().message.find("drained.csv"), std::string::npos) << g.error().message;
  EXPECT_NE(g.error().message.find("shorter than the strain grid"), std::string::npos) << g.error().message;
  EXPECT_NE(g.error().message.find("0.01"), std::string::npos) << g.error().message;
}

TEST(Misfit, IdenticalCurvesGiveZero) {
  auto c = make_curve(21, 0.03, q_lin, ev_lin, p_lin);
  auto g = resample(c, {0.0, 0.02, 21}, "x");
  ASSERT_TRUE(g);
  const MisfitTerms m = misfit(&*g, &*g, &*g, &*g, {});
  ASSERT_EQ(m.terms.size(), 4u);
  for (const auto& [k, v] : m.terms) EXPECT_EQ(v, 0.0) << k;
  EXPECT_EQ(m.total, 0.0);
}

TEST(Misfit, ConstantOffsetsGiveTheKnownNormalisedDistance) {
  const StrainGrid grid{0.0, 0.02, 21};
  auto lab = resample(make_curve(21, 0.02, q_lin, ev_lin, p_lin), grid, "lab");
  ASSERT_TRUE(lab);
  GridCurve dem = *lab;
  const double dq = 25e3, dev = 1e-3;
  for (auto& q : dem.q) q += dq;
  for (auto& e : dem.eps_v) e += dev;
  // range of the lab q on the grid: 2e7·0.02 = 400 kPa; of ε_v: 0.5·0.02 = 0.01.
  const MisfitWeights w{2.0, 0.5, 0.0, 0.0};
  const MisfitTerms m = misfit(&*lab, &dem, nullptr, nullptr, w);
  ASSERT_EQ(m.terms.size(), 2u);
  EXPECT_NEAR(m.terms.at("drained_q"), dq / 400e3, 1e-12);
  EXPECT_NEAR(m.terms.at("drained_eps_v"), dev / 0.01, 1e-12);
  EXPECT_NEAR(m.total, 2.0 * std::pow(dq / 400e3, 2) + 0.5 * std::pow(dev / 0.01, 2), 1e-14);
}

TEST(Misfit, StressPathOffsetNormalisedByThePathExtent) {
  // Undrained lab path straight up at p' = 400 kPa (q from 0 to 300 kPa): the DEM path shifted
  // by Δp' = 12 kPa lies at distance 12 kPa from every lab point and vice versa, so the path
  // term is 12 / max(range p' = 0, range q = 300) = 0.04. q is unchanged: undrained_q = 0.
  GridCurve lab;
  for (int k = 0; k <= 20; ++k) {
    lab.eps_a.push_back(0.001 * k);
    lab.q.push_back(15e3 * k);
    lab.p.push_back(400e3);
    lab.eps_v.push_back(0);
  }
  lab.p0 = 400e3;
  GridCurve dem = lab;
  for (auto& p : dem.p) p += 12e3;
  EXPECT_DOUBLE_EQ(path_scale(lab), 300e3);
  const MisfitTerms m = misfit(nullptr, nullptr, &lab, &dem, {});
  EXPECT_NEAR(m.terms.at("undrained_path"), 0.04, 1e-12);
  EXPECT_EQ(m.terms.at("undrained_q"), 0.0);
  EXPECT_NEAR(m.total, 0.04 * 0.04, 1e-15);
  // The path term does not depend on how the path is paced in strain: the same lab path
  // travelled twice as fast (and held at its end) is at distance 0.
  GridCurve fast = lab;
  for (std::size_t k = 0; k < fast.q.size(); ++k) fast.q[k] = std::min(300e3, 30e3 * static_cast<double>(k));
  EXPECT_NEAR(path_distance(fast.p, fast.q, lab.p, lab.q, 300e3), 0.0, 1e-15);
}

TEST(Misfit, PointToPolylineDistance) {
  const std::vector<double> xs{0, 1, 1}, ys{0, 0, 1};
  EXPECT_DOUBLE_EQ(point_polyline_distance(0.5, 0.3, xs, ys), 0.3);
  EXPECT_DOUBLE_EQ(point_polyline_distance(2, 0.5, xs, ys), 1.0);
  EXPECT_DOUBLE_EQ(point_polyline_distance(-3, -4, xs, ys), 5.0);
  EXPECT_DOUBLE_EQ(point_polyline_distance(4, 5, {1}, {1}), 5.0);
}

TEST(Misfit, LabCurvesThatCannotBeNormalisedAreRefused) {
  GridCurve flat;
  flat.eps_a = {0, 0.01, 0.02};
  flat.q = {1e3, 1e3, 1e3};
  flat.eps_v = {0, 0, 0};
  flat.p = {400e3, 400e3, 400e3};
  flat.p0 = 400e3;
  auto r = check_lab_curves(&flat, nullptr, {}, "d.csv", "");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("d.csv"), std::string::npos);
  EXPECT_TRUE(check_lab_curves(&flat, nullptr, {0, 0, 1, 1}, "d.csv", ""));  // drained weights 0
  EXPECT_FALSE(check_lab_curves(nullptr, &flat, {0, 0, 0, 1}, "", "u.csv"));  // path is one point
  EXPECT_FALSE((MisfitWeights{0, 0, 0, 0}.validate()));
  EXPECT_FALSE((MisfitWeights{-1, 0, 0, 0}.validate()));
}

}  // namespace
}  // namespace grainlab::calibration
