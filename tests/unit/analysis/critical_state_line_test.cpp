// Tests of the critical state line fit: points generated from known lines are recovered (exact
// data to 1e-6; ±0.002 deterministic noise within the linearised worst-case bound derived below),
// the fixed-ξ path with 2 and 3 p′ levels, ψ, the errors, the point of one test and the JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "analysis/critical_state_line.hpp"

namespace grainlab::analysis {
namespace {

constexpr double p_a = 101325.0;  // [Pa]

struct Line {
  double e_gamma, lambda, xi;
  double operator()(double p) const { return e_gamma - lambda * std::pow(p / p_a, xi); }
};

// 11 levels from 50 to 1600 kPa, a factor √2 apart.
std::vector<double> pressures() {
  std::vector<double> p;
  for (int k = 0; k <= 10; ++k) p.push_back(50e3 * std::pow(2.0, k / 2.0));
  return p;
}

std::vector<CslPoint> points_on(const Line& l, const std::vector<double>& ps, const std::vector<double>& noise = {}) {
  std::vector<CslPoint> out;
  for (std::size_t i = 0; i < ps.size(); ++i)
    out.push_back({ps[i], l(ps[i]) + (noise.empty() ? 0.0 : noise[i]), "T" + std::to_string(i + 1)});
  return out;
}

// The residual e − e_cs(p′) of the noisy point at p′.
double pts_residual(const CslFit& f, const Line& l, double p, double noise) { return l(p) + noise - f(p); }

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

TEST(CriticalStateLine, RecoversExactLinesWithFreeXi) {
  // The line and two others, so that the scan is not tuned to the default ξ. Their ξ lie
  // between the scan's grid nodes (0.1 + 0.005·k), so only the golden-section refinement gets
  // them to 1e-6.
  for (const Line l : {Line{0.90, 0.05, 0.7}, Line{0.75, 0.02, 0.3837}, Line{1.00, 0.10, 1.2163}}) {
    SCOPED_TRACE(testing::Message() << "xi = " << l.xi);
    auto f = fit_critical_state_line(points_on(l, pressures()));
    ASSERT_TRUE(f) << f.error().message;
    EXPECT_FALSE(f->xi_fixed);
    EXPECT_FALSE(f->xi_at_bound);
    EXPECT_NEAR(f->e_gamma, l.e_gamma, 1e-6);
    EXPECT_NEAR(f->lambda, l.lambda, 1e-6);
    EXPECT_NEAR(f->xi, l.xi, 1e-6);
    EXPECT_EQ(f->n, 11u);
    EXPECT_EQ(f->n_levels, 11u);
    EXPECT_GT(f->r2, 1.0 - 1e-12);
    EXPECT_LT(f->rmse, 1e-9);
    EXPECT_LT(f->max_abs_residual, 1e-9);
    EXPECT_EQ(f->form, "e_cs = e_Gamma - lambda*(p'/p_a)^xi");
    EXPECT_DOUBLE_EQ(f->p_ref, p_a);
  }
}

TEST(CriticalStateLine, NoisyPointsWithinTheDerivedTolerance) {
  // Tolerance: to first order the parameter error is δθ = (JᵀJ)⁻¹Jᵀ·δe, J the Jacobian of the
  // model at the true parameters (∂e/∂e_Γ = 1, ∂e/∂λ = −x, ∂e/∂ξ = −λ·x·ln(p′/p_a), x =
  // (p′/p_a)^ξ). With |δe_i| ≤ 0.002 the worst case over all signs is |δθ_k| ≤ 0.002·Σ_i|A_ki|,
  // A = (JᵀJ)⁻¹Jᵀ: for these 11 points e_Γ ± 0.0079, λ ± 0.0068, ξ ± 0.042. The test allows 20 %
  // more for second-order terms, and checks the error is the first-order one, A·δe, to 10 % of
  // the bound (a fit that stopped short of the least-squares minimum would not be).
  const Line l{0.90, 0.05, 0.7};
  const auto ps = pressures();
  const auto n = static_cast<Eigen::Index>(ps.size());
  Eigen::MatrixXd J(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double p = ps[static_cast<std::size_t>(i)], x = std::pow(p / p_a, l.xi);
    J(i, 0) = 1.0;
    J(i, 1) = -x;
    J(i, 2) = -l.lambda * x * std::log(p / p_a);
  }
  const Eigen::MatrixXd A = (J.transpose() * J).inverse() * J.transpose();
  const Eigen::Vector3d bound = 0.002 * A.cwiseAbs().rowwise().sum();
  EXPECT_NEAR(bound[0], 0.0079, 0.0001);  // the values quoted above and in docs/analysis.md
  EXPECT_NEAR(bound[1], 0.0068, 0.0001);
  EXPECT_NEAR(bound[2], 0.042, 0.001);

  // Two sign patterns: a fixed irregular one, and the worst case for ξ (the signs of A's ξ row).
  std::vector<std::vector<double>> patterns = {{+1, -1, -1, +1, -1, +1, +1, -1, +1, -1, -1}, {}};
  for (Eigen::Index i = 0; i < n; ++i) patterns[1].push_back(A(2, i) >= 0 ? 1.0 : -1.0);
  for (auto& s : patterns) {
    for (double& v : s) v *= 0.002;
    auto f = fit_critical_state_line(points_on(l, ps, s));
    ASSERT_TRUE(f) << f.error().message;
    EXPECT_FALSE(f->xi_fixed);
    const Eigen::Vector3d err(f->e_gamma - l.e_gamma, f->lambda - l.lambda, f->xi - l.xi);
    const Eigen::Vector3d linear = A * Eigen::Map<const Eigen::VectorXd>(s.data(), n);
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(std::abs(err[k]), 1.2 * bound[k]) << "parameter " << k;
      EXPECT_NEAR(err[k], linear[k], 0.1 * bound[k]) << "parameter " << k;
    }
    // The fitted line against the true one at each p′: to first order J_i·A·δe, so at most
    // 0.002·Σ_j|(J·A)_ij| (0.0022–0.0035 here, largest at the ends), 20 % more allowed.
    const Eigen::MatrixXd H = J * A;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double p = ps[static_cast<std::size_t>(i)];
      const double curve_bound = 0.002 * H.row(i).cwiseAbs().sum();
      EXPECT_LE(std::abs((*f)(p) - l(p)), 1.2 * curve_bound) << p;
      EXPECT_LE(std::abs(pts_residual(*f, l, p, s[static_cast<std::size_t>(i)])), 0.002 + 1.2 * curve_bound) << p;
    }
    // Least squares: the RMS residual is at most that of the true line, which is 0.002.
    EXPECT_LE(f->rmse, 0.002);
    EXPECT_LT(f->r2, 1.0);
    EXPECT_GT(f->r2, 0.99);
  }
  // The worst-case pattern moves ξ by nearly the whole bound (it is the worst case).
  const auto worst = fit_critical_state_line(points_on(l, ps, [&] {
    std::vector<double> s;
    for (Eigen::Index i = 0; i < n; ++i) s.push_back(A(2, i) >= 0 ? 0.002 : -0.002);
    return s;
  }()));
  ASSERT_TRUE(worst);
  EXPECT_GT(std::abs(worst->xi - l.xi), 0.8 * bound[2]);
}

TEST(CriticalStateLine, TwoAndThreeLevelsFixXi) {
  const Line l{0.90, 0.05, 0.7};
  for (const std::vector<double>& ps : {std::vector<double>{100e3, 400e3}, std::vector<double>{100e3, 400e3, 1600e3}}) {
    SCOPED_TRACE(ps.size());
    auto f = fit_critical_state_line(points_on(l, ps));
    ASSERT_TRUE(f) << f.error().message;
    EXPECT_TRUE(f->xi_fixed);
    EXPECT_EQ(f->xi, 0.7);
    EXPECT_EQ(f->n_levels, ps.size());
    EXPECT_NEAR(f->e_gamma, 0.90, 1e-9);
    EXPECT_NEAR(f->lambda, 0.05, 1e-9);
  }
  // The fixed value is the option's: data from ξ = 0.5 are recovered with xi_fixed = 0.5 ...
  const Line l5{0.85, 0.03, 0.5};
  CslFitOptions o;
  o.xi_fixed = 0.5;
  auto f5 = fit_critical_state_line(points_on(l5, {100e3, 400e3, 1600e3}), o);
  ASSERT_TRUE(f5);
  EXPECT_EQ(f5->xi, 0.5);
  EXPECT_NEAR(f5->e_gamma, 0.85, 1e-9);
  EXPECT_NEAR(f5->lambda, 0.03, 1e-9);
  // ... and with the default 0.7 the same three points leave residuals (the fit is not exact).
  auto f7 = fit_critical_state_line(points_on(l5, {100e3, 400e3, 1600e3}));
  ASSERT_TRUE(f7);
  EXPECT_GT(f7->max_abs_residual, 1e-4);
  EXPECT_LT(f7->r2, 1.0);

  // Six tests in three clusters (each within the 1.1 level ratio) are three levels: ξ fixed.
  auto fc = fit_critical_state_line(points_on(l, {100e3, 104e3, 400e3, 420e3, 1600e3, 1700e3}));
  ASSERT_TRUE(fc);
  EXPECT_EQ(fc->n, 6u);
  EXPECT_EQ(fc->n_levels, 3u);
  EXPECT_TRUE(fc->xi_fixed);

  // fix_xi fixes ξ with many levels too.
  CslFitOptions fix;
  fix.fix_xi = true;
  auto ff = fit_critical_state_line(points_on(l, pressures()), fix);
  ASSERT_TRUE(ff);
  EXPECT_TRUE(ff->xi_fixed);
  EXPECT_EQ(ff->n_levels, 11u);
  EXPECT_NEAR(ff->lambda, 0.05, 1e-9);
}

TEST(CriticalStateLine, StateParameterIsTheVerticalDistance) {
  CslFit f;
  f.e_gamma = 0.90;
  f.lambda = 0.05;
  f.xi = 0.7;
  // 0.9 − 0.05·(400/101.325)^0.7, computed by hand (Python) to 1e-15: 0.769259431350482.
  EXPECT_NEAR(f(400e3), 0.769259431350482, 1e-12);
  EXPECT_NEAR(f(50e3), 0.869503684029429, 1e-12);
  EXPECT_NEAR(f.state_parameter(0.769259431350482, 400e3), 0.0, 1e-12);
  EXPECT_NEAR(f.state_parameter(0.779259431350482, 400e3), 0.01, 1e-12);
  EXPECT_NEAR(f.state_parameter(0.759259431350482, 400e3), -0.01, 1e-12);
  EXPECT_TRUE(std::isnan(f(0.0)));
  EXPECT_TRUE(std::isnan(f(-1e5)));
  // And on a fitted line: a point of the data has ψ ≈ 0, one 0.01 looser has ψ = 0.01.
  const Line l{0.90, 0.05, 0.7};
  auto g = fit_critical_state_line(points_on(l, pressures()));
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->state_parameter(l(283e3), 283e3), 0.0, 1e-8);
  EXPECT_NEAR(g->state_parameter(l(283e3) + 0.01, 283e3), 0.01, 1e-8);
}

TEST(CriticalStateLine, ErrorsSayWhatIsWrong) {
  const Line l{0.90, 0.05, 0.7};
  auto one = fit_critical_state_line(points_on(l, {400e3, 400e3, 400e3}));
  ASSERT_FALSE(one);
  EXPECT_TRUE(contains(one.error().message, "at least 2 distinct mean stresses")) << one.error().message;
  auto close = fit_critical_state_line(points_on(l, {400e3, 410e3, 420e3}));
  ASSERT_FALSE(close);
  EXPECT_TRUE(contains(close.error().message, "400–420 kPa")) << close.error().message;
  auto empty = fit_critical_state_line({});
  ASSERT_FALSE(empty);
  EXPECT_TRUE(contains(empty.error().message, "no critical-state points")) << empty.error().message;

  auto neg = fit_critical_state_line({{100e3, 0.85, "A"}, {-200e3, 0.84, "B"}, {400e3, 0.82, "C"}});
  ASSERT_FALSE(neg);
  EXPECT_TRUE(contains(neg.error().message, "point 1 ('B')")) << neg.error().message;
  EXPECT_TRUE(contains(neg.error().message, "must be positive")) << neg.error().message;
  auto zero = fit_critical_state_line({{0.0, 0.85, "A"}, {400e3, 0.82, "C"}});
  EXPECT_FALSE(zero);
  auto nan_e = fit_critical_state_line({{100e3, std::nan(""), "A"}, {400e3, 0.82, "C"}});
  ASSERT_FALSE(nan_e);
  EXPECT_TRUE(contains(nan_e.error().message, "not finite")) << nan_e.error().message;

  // e rising with p′, with free ξ (5 levels) and with fixed ξ (2 levels).
  std::vector<CslPoint> rising;
  for (double p : {50e3, 100e3, 200e3, 400e3, 800e3}) rising.push_back({p, 0.6 + 0.02 * std::log(p / p_a), ""});
  auto r5 = fit_critical_state_line(rising);
  ASSERT_FALSE(r5);
  EXPECT_TRUE(contains(r5.error().message, "λ")) << r5.error().message;
  EXPECT_TRUE(contains(r5.error().message, "not positive")) << r5.error().message;
  auto r2 = fit_critical_state_line({{100e3, 0.80, ""}, {400e3, 0.81, ""}});
  ASSERT_FALSE(r2);
  EXPECT_TRUE(contains(r2.error().message, "not positive")) << r2.error().message;
  auto flat = fit_critical_state_line({{100e3, 0.80, ""}, {400e3, 0.80, ""}});
  EXPECT_FALSE(flat);  // λ = 0

  CslFitOptions bad;
  bad.xi_min = 1.5;
  bad.xi_max = 0.1;
  auto b = fit_critical_state_line(points_on(l, pressures()), bad);
  ASSERT_FALSE(b);
  EXPECT_TRUE(contains(b.error().message, "xi_min < xi_max")) << b.error().message;
}

TEST(CriticalStateLine, XiOutsideTheScanIsFlagged) {
  // Data from ξ = 2 with the scan ending at 1.5: ξ stops on the bound and says so.
  auto f = fit_critical_state_line(points_on(Line{0.9, 0.01, 2.0}, pressures()));
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_TRUE(f->xi_at_bound);
  EXPECT_DOUBLE_EQ(f->xi, 1.5);
}

TEST(CriticalStateLine, PointOfOneTestIsTheWindowMean) {
  // ε_a = 0 … 30 % in 0.1 % steps, p′ = 400 kPa + 1 MPa·ε_a, e = 0.7 − 0.1·ε_a. A window of
  // 2.05 % takes the 21 readings 28.0 … 30.0 % (the edge falls between readings), whose means are
  // p′ = 690 kPa and e = 0.671.
  TestCurve c;
  c.name = "D1";
  c.loading = Loading::Drained;
  for (int k = 0; k <= 300; ++k) {
    const double x = k * 0.001;
    c.eps_a.push_back(x);
    c.eps_v.push_back(-0.1 * x);
    c.q.push_back(800e3);
    c.p.push_back(400e3 + 1e6 * x);
    c.e.push_back(0.7 - 0.1 * x);
  }
  AnalysisOptions o;
  o.cs_window = 0.0205;
  auto pt = critical_state_point(c, o);
  ASSERT_TRUE(pt) << pt.error().message;
  EXPECT_NEAR(pt->p, 690e3, 1e-6);
  EXPECT_NEAR(pt->e, 0.671, 1e-12);
  EXPECT_EQ(pt->label, "D1");
  // Still dilating at dε_v/dε_a = −0.1 (the rule allows 0.05): not a critical state, and said so.
  ASSERT_TRUE(pt->stationary.has_value());
  EXPECT_FALSE(*pt->stationary);
  EXPECT_NEAR(pt->dilatancy, -0.1, 1e-9);
  EXPECT_NEAR(pt->q_change, 0.0, 1e-9);
  {
    TestCurve steady = c;
    for (double& v : steady.eps_v) v = -0.01;
    auto st = critical_state_point(steady, o);
    ASSERT_TRUE(st) << st.error().message;
    EXPECT_TRUE(st->stationary.value_or(false));
    EXPECT_NEAR(st->dilatancy, 0.0, 1e-9);
    // The line's JSON names the point that was not stationary and counts it.
    std::vector<CslPoint> pts{*pt, *st};
    pts[1].p = 1600e3;
    pts[1].e = 0.6;
    pts[1].label = "D2";
    auto f = fit_critical_state_line(pts);
    ASSERT_TRUE(f) << f.error().message;
    const auto j = csl_json(*f, pts);
    EXPECT_EQ(j.at("n_not_stationary"), 1u);
    ASSERT_TRUE(j.contains("warning"));
    const std::string w = j.at("warning");
    EXPECT_TRUE(contains(w, "1 of 2 tests")) << w;
    EXPECT_TRUE(contains(w, "D1: dε_v/dε_a = -0.100")) << w;
    EXPECT_FALSE(contains(w, "D2")) << w;
    EXPECT_EQ(j.at("points").at(0).at("stationary"), false);
    auto back = parse_csl_points(j, "csl.json");
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ((*back)[0].stationary, std::optional<bool>(false));
    EXPECT_EQ((*back)[1].stationary, std::optional<bool>(true));
    EXPECT_NEAR((*back)[0].dilatancy, -0.1, 1e-9);
    // Every point steady (or unknown, as in a hand-written line): no warning.
    pts[0].stationary.reset();
    EXPECT_FALSE(csl_json(*f, pts).contains("warning"));
    EXPECT_EQ(csl_json(*f, pts).at("n_not_stationary"), 0u);
  }

  c.e.clear();  // no void ratio and no e0
  auto none = critical_state_point(c, o);
  ASSERT_FALSE(none);
  EXPECT_TRUE(contains(none.error().message, "D1")) << none.error().message;
  EXPECT_TRUE(contains(none.error().message, "void ratio unknown")) << none.error().message;
}

TEST(CslJson, RoundTrip) {
  const Line l{0.90, 0.05, 0.7};
  const auto pts = points_on(l, pressures(), {0.001, -0.001, 0, 0.001, -0.001, 0, 0.001, -0.001, 0, 0.001, -0.001});
  auto f = fit_critical_state_line(pts);
  ASSERT_TRUE(f);
  const nlohmann::json j = nlohmann::json::parse(csl_json(*f, pts).dump(2));
  EXPECT_EQ(j.at("schema"), "grainlab.csl/1");
  EXPECT_DOUBLE_EQ(j.at("p_ref_kPa").get<double>(), 101.325);
  ASSERT_EQ(j.at("points").size(), 11u);
  const auto& p0 = j.at("points").at(0);
  EXPECT_EQ(p0.at("label"), "T1");
  EXPECT_DOUBLE_EQ(p0.at("p_kPa").get<double>(), 50.0);
  EXPECT_DOUBLE_EQ(p0.at("e").get<double>(), l(50e3) + 0.001);
  EXPECT_NEAR(p0.at("residual").get<double>(), p0.at("e").get<double>() - (*f)(50e3), 1e-15);
  EXPECT_NEAR(p0.at("e_cs_fit").get<double>(), (*f)(50e3), 1e-15);

  auto back = parse_csl_json(j, "csl.json");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->e_gamma, f->e_gamma);
  EXPECT_EQ(back->lambda, f->lambda);
  EXPECT_EQ(back->xi, f->xi);
  EXPECT_DOUBLE_EQ(back->p_ref, f->p_ref);
  EXPECT_EQ(back->xi_fixed, f->xi_fixed);
  EXPECT_EQ(back->xi_at_bound, f->xi_at_bound);
  EXPECT_EQ(back->r2, f->r2);
  EXPECT_EQ(back->rmse, f->rmse);
  EXPECT_EQ(back->max_abs_residual, f->max_abs_residual);
  EXPECT_EQ(back->n, f->n);
  EXPECT_EQ(back->n_levels, f->n_levels);
  EXPECT_EQ(back->form, f->form);
  EXPECT_NEAR(back->state_parameter(0.8, 300e3), f->state_parameter(0.8, 300e3), 1e-15);

  auto pts_back = parse_csl_points(j, "csl.json");
  ASSERT_TRUE(pts_back) << pts_back.error().message;
  ASSERT_EQ(pts_back->size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_NEAR((*pts_back)[i].p, pts[i].p, 1e-9 * pts[i].p);
    EXPECT_EQ((*pts_back)[i].e, pts[i].e);
    EXPECT_EQ((*pts_back)[i].label, pts[i].label);
  }
}

TEST(CslJson, ReaderNamesWhatIsMissingOrWrong) {
  const nlohmann::json minimal = {{"e_gamma", 0.934}, {"lambda", 0.019}, {"xi", 0.7}, {"p_ref_kPa", 101.325}};
  auto m = parse_csl_json(minimal, "toyoura.json");
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_NEAR((*m)(101325.0), 0.934 - 0.019, 1e-15);
  EXPECT_TRUE(std::isnan(m->r2));

  for (const char* key : {"e_gamma", "lambda", "xi", "p_ref_kPa"}) {
    nlohmann::json j = minimal;
    j.erase(key);
    auto r = parse_csl_json(j, "toyoura.json");
    ASSERT_FALSE(r) << key;
    EXPECT_TRUE(contains(r.error().message, "toyoura.json")) << r.error().message;
    EXPECT_TRUE(contains(r.error().message, std::string("missing key '") + key + "'")) << r.error().message;
  }
  nlohmann::json neg = minimal;
  neg["lambda"] = -0.01;
  EXPECT_FALSE(parse_csl_json(neg, "x"));
  nlohmann::json text = minimal;
  text["xi"] = "0.7";
  auto t = parse_csl_json(text, "x");
  ASSERT_FALSE(t);
  EXPECT_TRUE(contains(t.error().message, "'xi'")) << t.error().message;
  nlohmann::json form = minimal;
  form["form"] = "e_cs = e_Gamma - lambda*ln(p')";
  EXPECT_FALSE(parse_csl_json(form, "x"));
  nlohmann::json schema = minimal;
  schema["schema"] = "grainlab.results/1";
  EXPECT_FALSE(parse_csl_json(schema, "x"));

  auto nopts = parse_csl_points(minimal, "toyoura.json");
  ASSERT_FALSE(nopts);
  EXPECT_TRUE(contains(nopts.error().message, "missing key 'points'")) << nopts.error().message;
  nlohmann::json badpt = minimal;
  badpt["points"] = nlohmann::json::array({{{"label", "A"}, {"e", 0.8}}});
  auto bp = parse_csl_points(badpt, "toyoura.json");
  ASSERT_FALSE(bp);
  EXPECT_TRUE(contains(bp.error().message, "points[0]")) << bp.error().message;
  EXPECT_TRUE(contains(bp.error().message, "'p_kPa'")) << bp.error().message;
}

}  // namespace
}  // namespace grainlab::analysis
