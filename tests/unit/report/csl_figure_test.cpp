// The critical state line figure on three synthetic drained tests whose critical states lie on a
// known line: the series it holds (paths, points, fit, specimens with ψ) and the SVG it renders.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "report/csl_figure.hpp"

namespace grainlab::report {
namespace {

constexpr double p_a = 101325.0;  // [Pa]
double line(double p) { return 0.90 - 0.05 * std::pow(p / p_a, 0.7); }

struct Synthetic {
  std::vector<CslPath> paths;
  std::vector<analysis::CslPoint> points, specimens;
};

// Drained tests from p′0 = 100, 300, 800 kPa: p′ rises to 3p′0/(3 − M) with M = 1.2 while e moves
// linearly from e0 to the line. e0 puts the specimens above, below and above the line.
Synthetic synthetic() {
  Synthetic s;
  const double p0s[] = {100e3, 300e3, 800e3}, e0s[] = {0.87, 0.76, 0.72};
  for (int k = 0; k < 3; ++k) {
    const std::string label = "D" + std::to_string(k + 1);
    const double p_cs = 3 * p0s[k] / (3 - 1.2), e_cs = line(p_cs);
    CslPath path{label, {}, {}};
    for (int i = 0; i <= 50; ++i) {
      const double t = i / 50.0;
      path.p.push_back(p0s[k] + t * (p_cs - p0s[k]));
      path.e.push_back(e0s[k] + t * (e_cs - e0s[k]));
    }
    s.paths.push_back(path);
    s.points.push_back({p_cs, e_cs, label});
    s.specimens.push_back({p0s[k], e0s[k], label});
  }
  return s;
}

const plot::Series* find(const plot::Figure& f, const std::string& name) {
  for (const auto& s : f.series)
    if (s.name == name) return &s;
  return nullptr;
}

// The legend entry of test k: its label, e0, p′0 and (with the line) ψ = e0 − e_cs(p′0).
std::string entry(const analysis::CslPoint& sp, bool with_psi) {
  std::string t = fmt::format("{}: e0 = {:.3f}, p′0 = {:g} kPa", sp.label, sp.e, sp.p / 1e3);
  if (with_psi) t += fmt::format(", ψ = {:+.3f}", sp.e - line(sp.p));
  return t;
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t k = s.find(what); k != std::string::npos; k = s.find(what, k + 1)) ++n;
  return n;
}

TEST(CslFigure, HoldsPathsPointsFitAndSpecimens) {
  const Synthetic s = synthetic();
  auto fit = analysis::fit_critical_state_line(s.points);
  ASSERT_TRUE(fit) << fit.error().message;
  const plot::Figure f = csl_figure("CSL, Cu = 1.1", s.paths, s.points, *fit, s.specimens);

  EXPECT_EQ(f.title, "CSL, Cu = 1.1");
  EXPECT_EQ(f.x.scale, plot::Scale::Log10);
  EXPECT_NE(f.x.label.find("p′ [kPa]"), std::string::npos);
  EXPECT_EQ(f.y.label, "void ratio e");
  // 3 paths, the points, the fit, 3 ψ segments and 3 specimen markers.
  EXPECT_EQ(f.series.size(), 11u);

  for (int k = 0; k < 3; ++k) {
    // One legend row per test: the path carries its specimen's e0, p′0 and ψ.
    const auto* path = find(f, entry(s.specimens[k], true));
    ASSERT_NE(path, nullptr) << entry(s.specimens[k], true);
    EXPECT_EQ(path->style, plot::SeriesStyle::Line);
    EXPECT_EQ(path->color, plot::palette_color(k));
    EXPECT_DOUBLE_EQ(path->x.front(), s.paths[k].p.front() / 1e3);  // kPa
    EXPECT_DOUBLE_EQ(path->y.back(), s.paths[k].e.back());
  }
  const auto* pts = find(f, "critical states (3)");
  ASSERT_NE(pts, nullptr);
  EXPECT_EQ(pts->style, plot::SeriesStyle::Markers);
  ASSERT_EQ(pts->x.size(), 3u);
  EXPECT_DOUBLE_EQ(pts->x[1], 500.0);  // 3·300/1.8 kPa
  EXPECT_DOUBLE_EQ(pts->y[1], line(500e3));

  // Three levels: ξ fixed at 0.7, which is the line's, so the fit is the line.
  const plot::Series* csl = nullptr;
  for (const auto& x : f.series)
    if (x.dashed) csl = &x;
  ASSERT_NE(csl, nullptr);
  EXPECT_EQ(csl->name, "CSL e_cs = 0.9000 − 0.05·(p′/101.325 kPa)^0.700 (ξ fixed), R² = 1.0000");
  // Over the points and specimens (100 … 1333 kPa), widened by 1.25 at each end.
  EXPECT_NEAR(csl->x.front(), 100.0 / 1.25, 1e-9);
  EXPECT_NEAR(csl->x.back(), 800.0 / 1.8 * 3 * 1.25, 1e-9);
  for (std::size_t i = 0; i < csl->x.size(); ++i) EXPECT_NEAR(csl->y[i], line(csl->x[i] * 1e3), 1e-9);

  for (int k = 0; k < 3; ++k) {
    const auto& sp = s.specimens[k];
    const double psi = sp.e - line(sp.p);
    // The marker at (p′0, e0): unnamed (its path's entry names it), in the path's colour.
    bool marker = false, segment = false;
    for (const auto& x : f.series) {
      if (x.style == plot::SeriesStyle::Markers && x.x.size() == 1 && x.x[0] == sp.p / 1e3) {
        marker = true;
        EXPECT_TRUE(x.name.empty()) << x.name;
        EXPECT_EQ(x.y[0], sp.e);
        EXPECT_EQ(x.color, plot::palette_color(k));
      }
      // The ψ segment: unnamed, vertical at p′0, from e0 to the line.
      if (x.style == plot::SeriesStyle::Line && x.x.size() == 2 && x.x[0] == sp.p / 1e3 && x.x[1] == sp.p / 1e3) {
        segment = true;
        EXPECT_TRUE(x.name.empty()) << x.name;
        EXPECT_DOUBLE_EQ(x.y[0], sp.e);
        EXPECT_NEAR(x.y[1], line(sp.p), 1e-9);
        EXPECT_NEAR(x.y[0] - x.y[1], psi, 1e-9);
        EXPECT_EQ(x.color, plot::palette_color(k));
      }
    }
    EXPECT_TRUE(marker) << sp.label;
    EXPECT_TRUE(segment) << sp.label;
  }
}

TEST(CslFigure, RendersToSvgWithEverySeries) {
  const Synthetic s = synthetic();
  auto fit = analysis::fit_critical_state_line(s.points);
  ASSERT_TRUE(fit);
  const plot::Figure f = csl_figure("CSL", s.paths, s.points, *fit, s.specimens);
  const std::string svg = plot::render_svg(f);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_EQ(count(svg, "</svg>"), 1u);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
  for (const auto& sp : s.specimens) EXPECT_EQ(count(svg, ">" + plot::xml_escape(entry(sp, true)) + "</text>"), 1u);
  EXPECT_EQ(count(svg, ">critical states (3)</text>"), 1u);
  EXPECT_EQ(count(svg, ">" + plot::xml_escape("CSL e_cs = 0.9000 − 0.05·(p′/101.325 kPa)^0.700 (ξ fixed), R² = 1.0000") +
                           "</text>"),
            1u);
  EXPECT_EQ(count(svg, "ψ = "), 3u);
  // Lines: 3 paths, the fit, 3 ψ segments. Circles: 3 points + 3 specimens, and the points'
  // legend marker.
  EXPECT_EQ(count(svg, "<path "), 7u);
  EXPECT_EQ(count(svg, "<circle "), 7u);
  EXPECT_EQ(count(svg, "stroke-dasharray"), 2u);  // the fit and its legend sample
  // A log axis over at least 80 … 1667 kPa with decade labels.
  const auto L = plot::layout_figure(f);
  EXPECT_EQ(L.x.scale, plot::Scale::Log10);
  EXPECT_LE(L.x.lo, 80.0);
  EXPECT_GE(L.x.hi, 1666.0);
  EXPECT_NE(svg.find(">100</text>"), std::string::npos);
  EXPECT_NE(svg.find(">1000</text>"), std::string::npos);
}

TEST(CslFigure, WithoutAFitHasNoLineAndNoPsi) {
  const Synthetic s = synthetic();
  const plot::Figure f = csl_figure("CSL", s.paths, s.points, std::nullopt, s.specimens);
  EXPECT_EQ(f.series.size(), 3u + 1u + 3u);
  for (const auto& x : f.series) {
    EXPECT_FALSE(x.dashed);
    EXPECT_EQ(x.name.find("ψ"), std::string::npos);
  }
  EXPECT_NE(find(f, entry(s.specimens[0], false)), nullptr);
  const std::string svg = plot::render_svg(f);
  EXPECT_EQ(svg.find("stroke-dasharray"), std::string::npos);
  EXPECT_EQ(count(svg, "<circle "), 7u);
}

TEST(CslFigure, SpecimenWithoutAPathHasItsOwnEntry) {
  Synthetic s = synthetic();
  s.specimens.push_back({250e3, 0.80, "S9"});
  auto fit = analysis::fit_critical_state_line(s.points);
  ASSERT_TRUE(fit);
  const plot::Figure f = csl_figure("CSL", s.paths, s.points, *fit, s.specimens);
  const auto* m = find(f, entry(s.specimens.back(), true));
  ASSERT_NE(m, nullptr) << entry(s.specimens.back(), true);
  EXPECT_EQ(m->style, plot::SeriesStyle::Markers);
  EXPECT_EQ(m->color, plot::palette_color(3));  // the next colour after the three paths
  // A path without a specimen keeps its plain label.
  const plot::Figure g = csl_figure("CSL", s.paths, s.points, *fit, {});
  EXPECT_NE(find(g, "D2"), nullptr);
}

TEST(CslFigure, PathOfATestCurve) {
  analysis::TestCurve c;
  c.name = "D7";
  c.p = {400e3, 450e3, 500e3};
  c.eps_v = {0.0, 0.01, -0.02};
  c.e0 = 0.7;
  auto p = csl_path(c);
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(p->label, "D7");
  ASSERT_EQ(p->e.size(), 3u);
  EXPECT_DOUBLE_EQ(p->e[0], 0.7);
  EXPECT_NEAR(p->e[1], 0.7 - 1.7 * 0.01, 1e-15);
  EXPECT_NEAR(p->e[2], 0.7 + 1.7 * 0.02, 1e-15);
  c.e = {0.69, 0.68, 0.67};  // the e series wins over e0
  EXPECT_DOUBLE_EQ(csl_path(c)->e[2], 0.67);
  c.e.clear();
  c.e0 = analysis::nan;
  auto none = csl_path(c);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("D7"), std::string::npos);
}

}  // namespace
}  // namespace grainlab::report
