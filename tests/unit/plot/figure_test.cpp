// Tests of plot::render_svg and its layout helpers: well-formed XML, nice ticks on known ranges,
// log-axis pixel mapping against hand-computed positions, escaping.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/scratch.hpp"
#include "plot/figure.hpp"

namespace gp = grainlab::plot;

namespace {

// A small XML well-formedness checker: one root element, properly nested and closed tags,
// quoted attributes without duplicates, no raw '<' or '&' outside known entities in text or
// attribute values. Returns "" when well formed, else what is wrong and where.
std::string xml_problem(const std::string& s) {
  std::vector<std::string> stack;
  std::size_t i = 0;
  int roots = 0;
  auto check_entities = [&](std::size_t a, std::size_t b) -> std::string {
    for (std::size_t k = a; k < b; ++k) {
      if (s[k] == '<') return "raw '<' at " + std::to_string(k);
      if (s[k] == '&') {
        const std::size_t semi = s.find(';', k);
        if (semi == std::string::npos || semi > b) return "unterminated entity at " + std::to_string(k);
        const std::string ent = s.substr(k + 1, semi - k - 1);
        if (ent != "amp" && ent != "lt" && ent != "gt" && ent != "quot" && ent != "apos" &&
            !(ent.size() > 1 && ent[0] == '#'))
          return "unknown entity &" + ent + "; at " + std::to_string(k);
      }
    }
    return "";
  };
  while (i < s.size()) {
    if (s[i] != '<') {
      const std::size_t next = s.find('<', i);
      const std::size_t end = next == std::string::npos ? s.size() : next;
      if (stack.empty()) {
        for (std::size_t k = i; k < end; ++k)
          if (!std::isspace(static_cast<unsigned char>(s[k]))) return "text outside root at " + std::to_string(k);
      }
      if (auto p = check_entities(i, end); !p.empty()) return p;
      i = end;
      continue;
    }
    if (s.compare(i, 5, "<?xml") == 0) {
      if (i != 0) return "XML declaration not at start";
      const std::size_t e = s.find("?>", i);
      if (e == std::string::npos) return "unterminated declaration";
      i = e + 2;
      continue;
    }
    if (s.compare(i, 4, "<!--") == 0) {
      const std::size_t e = s.find("-->", i);
      if (e == std::string::npos) return "unterminated comment";
      i = e + 3;
      continue;
    }
    const std::size_t close = s.find('>', i);
    if (close == std::string::npos) return "unterminated tag at " + std::to_string(i);
    std::string tag = s.substr(i + 1, close - i - 1);
    i = close + 1;
    if (!tag.empty() && tag[0] == '/') {
      const std::string name = tag.substr(1);
      if (stack.empty() || stack.back() != name) return "mismatched </" + name + ">";
      stack.pop_back();
      continue;
    }
    const bool self_closing = !tag.empty() && tag.back() == '/';
    if (self_closing) tag.pop_back();
    std::size_t k = 0;
    while (k < tag.size() && !std::isspace(static_cast<unsigned char>(tag[k]))) ++k;
    const std::string name = tag.substr(0, k);
    if (name.empty() || !std::isalpha(static_cast<unsigned char>(name[0]))) return "bad tag name <" + tag + ">";
    // Attributes: name="value" pairs.
    std::map<std::string, int> seen;
    while (k < tag.size()) {
      while (k < tag.size() && std::isspace(static_cast<unsigned char>(tag[k]))) ++k;
      if (k >= tag.size()) break;
      const std::size_t eq = tag.find('=', k);
      if (eq == std::string::npos) return "attribute without value in <" + name + ">";
      const std::string an = tag.substr(k, eq - k);
      if (an.empty() || an.find_first_of(" \t\"'<>") != std::string::npos) return "bad attribute name '" + an + "'";
      if (seen[an]++) return "duplicate attribute " + an + " in <" + name + ">";
      if (eq + 1 >= tag.size() || (tag[eq + 1] != '"' && tag[eq + 1] != '\'')) return "unquoted attribute " + an;
      const char q = tag[eq + 1];
      const std::size_t endq = tag.find(q, eq + 2);
      if (endq == std::string::npos) return "unterminated attribute " + an;
      const std::string val = tag.substr(eq + 2, endq - eq - 2);
      if (val.find('<') != std::string::npos) return "'<' in attribute " + an;
      k = endq + 1;
    }
    if (stack.empty()) ++roots;
    if (roots > 1) return "more than one root element";
    if (!self_closing) stack.push_back(name);
  }
  if (!stack.empty()) return "unclosed <" + stack.back() + ">";
  if (roots != 1) return "no root element";
  return "";
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

std::vector<double> values(const gp::AxisLayout& L) {
  std::vector<double> v;
  for (const auto& t : L.ticks)
    if (t.major) v.push_back(t.value);
  return v;
}

gp::Axis axis(std::string label, std::optional<double> lo = {}, std::optional<double> hi = {}) {
  gp::Axis a;
  a.label = std::move(label);
  a.min = lo;
  a.max = hi;
  return a;
}

gp::Axis log_axis(std::optional<double> lo = {}, std::optional<double> hi = {}) {
  gp::Axis a = axis("", lo, hi);
  a.scale = gp::Scale::Log10;
  return a;
}

gp::Series series(std::string name, std::vector<double> x, std::vector<double> y,
                  gp::SeriesStyle style = gp::SeriesStyle::Line) {
  gp::Series s;
  s.name = std::move(name);
  s.x = std::move(x);
  s.y = std::move(y);
  s.style = style;
  return s;
}

std::string fmt_px(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

gp::Figure sample_figure() {
  gp::Figure f;
  f.title = "Grading <Cu = 2.5> & \"d50\" — ε′";
  f.x.label = "Grain size d (mm)";
  f.x.scale = gp::Scale::Log10;
  f.y = axis("Percent passing (%)", 0.0, 100.0);
  f.y2 = axis("σ′ (kPa)");
  gp::Bars b;
  b.name = "fraction";
  b.edges = {0.1, 0.2, 0.5, 1.0};
  b.heights = {10, 30, 20};
  f.bars.push_back(b);
  f.series.push_back(series("target", {0.1, 0.5, 1.0, 2.0}, {0, 40, 80, 100}));
  f.series.push_back(series("realised", {0.1, NAN, 1.0, 2.0}, {0, 40, 80, 100}, gp::SeriesStyle::LineMarkers));
  f.series.back().dashed = true;
  f.series.push_back(series("steps", {0.2, 0.4, 0.8}, {5, 10, 20}, gp::SeriesStyle::Steps));
  f.series.back().on_secondary_y = true;
  f.series.push_back(series("", {0.3}, {50}, gp::SeriesStyle::Markers));
  return f;
}

}  // namespace

TEST(PlotXmlChecker, RejectsBrokenDocuments) {
  // The checker itself must catch what it is meant to catch.
  EXPECT_EQ(xml_problem("<a><b/></a>"), "");
  EXPECT_NE(xml_problem("<a><b></a>"), "");
  EXPECT_NE(xml_problem("<a x=1/>"), "");
  EXPECT_NE(xml_problem("<a>x & y</a>"), "");
  EXPECT_NE(xml_problem("<a/><b/>"), "");
  EXPECT_NE(xml_problem("<a x=\"1\" x=\"2\"/>"), "");
}

TEST(PlotRenderSvg, WellFormedWithAllElementKinds) {
  const std::string svg = gp::render_svg(sample_figure());
  EXPECT_EQ(xml_problem(svg), "") << svg;
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_EQ(count(svg, "<svg "), 1u);
  EXPECT_EQ(count(svg, "</svg>"), 1u);
  // 3 bars + legend swatch for the bars.
  EXPECT_GE(count(svg, "<rect "), 3u + 1u);
  // Markers: 3 finite points of "realised", 1 of the unnamed series, 1 legend marker.
  EXPECT_EQ(count(svg, "<circle "), 5u);
  // Legend has the three named series and the bars, not the unnamed series.
  EXPECT_NE(svg.find(">target</text>"), std::string::npos);
  EXPECT_NE(svg.find(">realised</text>"), std::string::npos);
  EXPECT_NE(svg.find(">fraction</text>"), std::string::npos);
  EXPECT_NE(svg.find("stroke-dasharray"), std::string::npos);
}

TEST(PlotRenderSvg, EmptyAndDegenerateFiguresStayWellFormed) {
  gp::Figure empty;
  EXPECT_EQ(xml_problem(gp::render_svg(empty)), "");
  gp::Figure one;
  one.x.scale = gp::Scale::Log10;
  one.series.push_back(series("p", {1.0}, {1.0}));
  one.series.push_back(series("bad", {-1.0, 0.0, NAN}, {INFINITY, 1.0, 2.0}));
  const std::string svg = gp::render_svg(one);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
}

TEST(PlotRenderSvg, NonFiniteBreaksLine) {
  gp::Figure f;
  f.series.push_back(series("a", {0, 1, 2, 3, 4}, {0, 1, NAN, 3, 4}));
  const std::string svg = gp::render_svg(f);
  const std::regex path_re("<path d=\"([^\"]*)\"");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, path_re));
  const std::string d = m[1];
  EXPECT_EQ(count(d, "M"), 2u) << d;  // two pieces
  EXPECT_EQ(count(d, "L"), 2u) << d;  // 0→1 and 3→4
}

TEST(PlotTicks, NiceLinearTicksOnKnownRanges) {
  EXPECT_EQ(gp::nice_linear_ticks(0, 1, 5), (std::vector<double>{0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0}));
  const auto t100 = gp::nice_linear_ticks(0, 100, 5);
  ASSERT_EQ(t100.size(), 6u);
  for (std::size_t i = 0; i < t100.size(); ++i) EXPECT_DOUBLE_EQ(t100[i], 20.0 * static_cast<double>(i));
  const auto tneg = gp::nice_linear_ticks(-3.2, 7.9, 6);  // step 2
  EXPECT_EQ(tneg, (std::vector<double>{-2, 0, 2, 4, 6}));
  EXPECT_TRUE(gp::nice_linear_ticks(1, 1).empty());
}

TEST(PlotTicks, AutomaticLinearRangeWidensToTicks) {
  const auto L = gp::layout_axis(gp::Axis{}, 0.13, 0.87);
  EXPECT_DOUBLE_EQ(L.lo, 0.1);
  EXPECT_DOUBLE_EQ(L.hi, 0.9);
  const auto v = values(L);
  ASSERT_FALSE(v.empty());
  EXPECT_NEAR(v.front(), 0.1, 1e-12);
  EXPECT_NEAR(v.back(), 0.9, 1e-12);
  // Labels carry the decimals the step needs.
  EXPECT_EQ(L.ticks.front().label, "0.1");
  const auto Lf = gp::layout_axis(axis("", 0.0, 100.0), 3, 42);
  EXPECT_DOUBLE_EQ(Lf.lo, 0.0);
  EXPECT_DOUBLE_EQ(Lf.hi, 100.0);
  EXPECT_EQ(Lf.ticks.back().label, "100");
}

TEST(PlotTicks, LogDecadesAndOneTwoFive) {
  // Four decades: labelled decades only, minor 2..9 unlabelled.
  const auto L = gp::layout_axis(log_axis(), 0.013, 87.0);
  EXPECT_DOUBLE_EQ(L.lo, 0.01);
  EXPECT_DOUBLE_EQ(L.hi, 100.0);
  const auto v = values(L);
  ASSERT_EQ(v.size(), 5u);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(v[static_cast<std::size_t>(k)], std::pow(10.0, k - 2), 1e-15);
  EXPECT_EQ(L.ticks.front().label, "0.01");
  std::size_t minor = 0;
  for (const auto& t : L.ticks)
    if (!t.major) {
      ++minor;
      EXPECT_TRUE(t.label.empty());
    }
  EXPECT_EQ(minor, 4u * 8u);
  // Under two decades: 1, 2, 5 labelled, ends snapped to the 1-2-5 sequence.
  const auto S = gp::layout_axis(log_axis(), 0.25, 3.0);
  EXPECT_DOUBLE_EQ(S.lo, 0.2);
  EXPECT_DOUBLE_EQ(S.hi, 5.0);
  std::vector<std::string> labels;
  for (const auto& t : S.ticks)
    if (!t.label.empty()) labels.push_back(t.label);
  EXPECT_EQ(labels, (std::vector<std::string>{"0.2", "0.5", "1", "2", "5"}));
}

TEST(PlotMapping, LogAxisKnownPixels) {
  gp::AxisLayout L;
  L.scale = gp::Scale::Log10;
  L.lo = 0.01;
  L.hi = 10.0;  // three decades over 300 px: 100 px per decade
  EXPECT_NEAR(gp::to_pixel(L, 0.01, 100, 400), 100.0, 1e-9);
  EXPECT_NEAR(gp::to_pixel(L, 0.1, 100, 400), 200.0, 1e-9);
  EXPECT_NEAR(gp::to_pixel(L, 1.0, 100, 400), 300.0, 1e-9);
  EXPECT_NEAR(gp::to_pixel(L, 10.0, 100, 400), 400.0, 1e-9);
  EXPECT_NEAR(gp::to_pixel(L, 2.0, 100, 400), 300.0 + 100.0 * std::log10(2.0), 1e-9);
  EXPECT_TRUE(std::isnan(gp::to_pixel(L, 0.0, 100, 400)));
  EXPECT_TRUE(std::isnan(gp::to_pixel(L, -1.0, 100, 400)));
  L.reversed = true;
  EXPECT_NEAR(gp::to_pixel(L, 10.0, 100, 400), 100.0, 1e-9);
  EXPECT_NEAR(gp::to_pixel(L, 0.1, 100, 400), 300.0, 1e-9);
}

TEST(PlotMapping, RenderedMarkerSitsAtComputedPixel) {
  gp::Figure f;
  f.x = log_axis(0.01, 10.0);
  f.y = axis("", 0.0, 100.0);
  f.legend = false;
  f.series.push_back(series("", {1.0}, {25.0}, gp::SeriesStyle::Markers));
  const std::string svg = gp::render_svg(f);
  const gp::PlotArea A = gp::plot_area(f);
  const double ex = A.left + A.width * 2.0 / 3.0;    // 1 mm is 2 of 3 decades from 0.01
  const double ey = A.top + A.height * (1.0 - 0.25);  // 25 of 100, y downwards
  const std::regex re("<circle cx=\"([0-9.]+)\" cy=\"([0-9.]+)\"");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, re)) << svg;
  EXPECT_NEAR(std::stod(m[1]), ex, 0.006);
  EXPECT_NEAR(std::stod(m[2]), ey, 0.006);
}

TEST(PlotEscape, XmlSpecialsAndUnicode) {
  EXPECT_EQ(gp::xml_escape("a<b & c>\"d\" 'e'"), "a&lt;b &amp; c&gt;&quot;d&quot; &apos;e&apos;");
  EXPECT_EQ(gp::xml_escape("ε_a σ′ — µm"), "ε_a σ′ — µm");  // valid UTF-8 kept
  EXPECT_EQ(gp::xml_escape(std::string("x\x01y")), "x\xEF\xBF\xBDy");  // control char
  EXPECT_EQ(gp::xml_escape(std::string("\xC3(")), "\xEF\xBF\xBD(");     // truncated sequence
  EXPECT_EQ(gp::xml_escape(std::string("\xED\xA0\x80")), "\xEF\xBF\xBD\xEF\xBF\xBD\xEF\xBF\xBD");  // surrogate
  const std::string svg = gp::render_svg(sample_figure());
  EXPECT_NE(svg.find("Grading &lt;Cu = 2.5&gt; &amp; &quot;d50&quot; — ε′"), std::string::npos);
  EXPECT_NE(svg.find("σ′ (kPa)"), std::string::npos);
}

TEST(PlotFormat, TickLabels) {
  EXPECT_EQ(gp::format_tick(0.30000000000000004, 0.1), "0.3");
  EXPECT_EQ(gp::format_tick(-1e-17, 0.1), "0");
  EXPECT_EQ(gp::format_tick(20, 20), "20");
  EXPECT_EQ(gp::format_tick(0.05, 0.05), "0.05");
  EXPECT_EQ(gp::format_tick(2e-5, 1e-5), "2e-05");
}

TEST(PlotWriteSvg, WritesFileAndNamesPathOnError) {
  const auto dir = grainlab::test::scratch_dir("plot");
  std::filesystem::create_directories(dir);
  const auto p = dir / "fig.svg";
  std::filesystem::remove(p);
  ASSERT_TRUE(gp::write_svg(sample_figure(), p).has_value());
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), gp::render_svg(sample_figure()));
  std::filesystem::remove(p);
  const auto bad = dir / "no_such_dir" / "fig.svg";
  auto r = gp::write_svg(sample_figure(), bad);
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("no_such_dir"), std::string::npos);
}

// Secondary axis: its own range and tick labels on the right of the plot area; a series on it
// is mapped with that range (y2 from 0 to 1000: the point 500 sits mid-height).
TEST(PlotSecondaryAxis, OwnRangeAndRightLabels) {
  gp::Figure f;
  f.legend = false;
  f.y = axis("left", 0.0, 1.0);
  f.y2 = axis("right", 0.0, 1000.0);
  f.series.push_back(series("", {0.0, 1.0}, {0.0, 1.0}));
  f.series.push_back(series("", {0.5}, {500.0}, gp::SeriesStyle::Markers));
  f.series.back().on_secondary_y = true;
  const std::string svg = gp::render_svg(f);
  const gp::PlotArea A = gp::plot_area(f);
  const std::regex label_re("<text x=\"([0-9.]+)\" y=\"[0-9.]+\" text-anchor=\"start\">1000</text>");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, label_re)) << svg;
  EXPECT_GT(std::stod(m[1]), A.left + A.width);
  const std::regex circle_re("<circle cx=\"([0-9.]+)\" cy=\"([0-9.]+)\"");
  ASSERT_TRUE(std::regex_search(svg, m, circle_re));
  EXPECT_NEAR(std::stod(m[2]), A.top + A.height / 2, 0.006);
  const auto L = gp::layout_figure(f);
  ASSERT_TRUE(L.y2.has_value());
  EXPECT_DOUBLE_EQ(L.y2->hi, 1000.0);
}

// Steps hold y until the next x (post steps): (0,0),(1,1),(2,0) draws M x0,y0 L x1,y0 L x1,y1 ...
TEST(PlotSteps, PostStepPath) {
  gp::Figure f;
  f.legend = false;
  f.x = axis("", 0.0, 2.0);
  f.y = axis("", 0.0, 1.0);
  f.series.push_back(series("", {0, 1, 2}, {0, 1, 0}, gp::SeriesStyle::Steps));
  const std::string svg = gp::render_svg(f);
  const gp::PlotArea A = gp::plot_area(f);
  auto X = [&](double v) { return fmt_px(A.left + A.width * v / 2.0); };
  auto Y = [&](double v) { return fmt_px(A.top + A.height * (1.0 - v)); };
  const std::string expect = "M" + X(0) + "," + Y(0) + "L" + X(1) + "," + Y(0) + "L" + X(1) + "," + Y(1) +
                             "L" + X(2) + "," + Y(1) + "L" + X(2) + "," + Y(0);
  EXPECT_NE(svg.find("d=\"" + expect + "\""), std::string::npos) << expect << "\n" << svg;
}

// The automatic legend goes to the corner with least data: a curve along the top-left to
// bottom-right diagonal leaves the top-right (and bottom-left) free; a rising curve (bottom-left
// to top-right) leaves the top-left free.
TEST(PlotLegend, AutoCornerAvoidsData) {
  gp::Figure f;
  f.x = axis("", 0.0, 1.0);
  f.y = axis("", 0.0, 1.0);
  std::vector<double> x, y;
  for (int i = 0; i <= 100; ++i) {
    x.push_back(i / 100.0);
    y.push_back(i / 100.0);
  }
  f.series.push_back(series("rising", x, y));
  const std::string svg = gp::render_svg(f);
  const gp::PlotArea A = gp::plot_area(f);
  const std::regex re("<g class=\"legend\">\n<rect x=\"([0-9.]+)\" y=\"([0-9.]+)\"");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, re));
  EXPECT_LT(std::stod(m[1]), A.left + A.width / 2);  // left
  EXPECT_LT(std::stod(m[2]), A.top + A.height / 2);  // top
}

// Dense data: points at the same pixel as the previous one are not repeated in the path, but a
// piece's last point always is (the line still ends where the data end).
TEST(PlotRenderSvg, DensePointsCollapse) {
  gp::Figure f;
  f.legend = false;
  f.x = axis("", 0.0, 1.0);
  f.y = axis("", 0.0, 1.0);
  f.series.push_back(series("", {0, 1e-9, 2e-9, 1 - 1e-9, 1}, {0, 0, 0, 1, 1}));
  const std::string svg = gp::render_svg(f);
  const std::regex path_re("<path d=\"([^\"]*)\"");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, path_re));
  const std::string d = m[1];
  EXPECT_EQ(count(d, "L"), 2u) << d;  // (1−1e-9, 1) and the final (1, 1)
  const gp::PlotArea A = gp::plot_area(f);
  EXPECT_NE(d.find("L" + fmt_px(A.left + A.width) + "," + fmt_px(A.top)), std::string::npos) << d;
}

namespace {

// Labels of points that nearly coincide (seeds at one state) do not overprint: each later one
// moves down a line (font size + 2 px); a label with room stays where it was asked.
TEST(PlotLabels, LabelsOfCoincidentPointsAreStackedNotOverprinted) {
  gp::Figure f;
  f.x = axis("", 0.0, 10.0);
  f.y = axis("", 0.0, 100.0);
  f.legend = false;
  f.labels.push_back({2.0, 50.0, "first", "#111111", 5.0, -5.0, false});
  f.labels.push_back({2.0, 50.2, "second", "#222222", 5.0, -5.0, false});
  f.labels.push_back({2.0, 49.9, "third", "#333333", 5.0, -5.0, false});
  f.labels.push_back({8.0, 50.0, "apart", "#444444", 5.0, -5.0, false});
  const std::string svg = gp::render_svg(f);
  auto y_of = [&](const char* color) {
    const std::regex re(std::string("<text x=\"[0-9.]+\" y=\"([0-9.]+)\" fill=\"") + color + "\">");
    std::smatch m;
    EXPECT_TRUE(std::regex_search(svg, m, re)) << color;
    return std::stod(m[1]);
  };
  const gp::PlotArea A = gp::plot_area(f);
  const double asked = A.top + A.height * 0.5 - 5.0;
  EXPECT_NEAR(y_of("#111111"), asked, 0.01);
  const double y2 = y_of("#222222"), y3 = y_of("#333333");
  EXPECT_GE(std::abs(y2 - y_of("#111111")), 12.9);
  EXPECT_GE(std::abs(y3 - y_of("#111111")), 12.9);
  EXPECT_GE(std::abs(y3 - y2), 12.9);
  EXPECT_NEAR(y_of("#444444"), asked, 0.01);  // no neighbour: not moved
}

TEST(PlotLabels, TextAtDataPointWithOffsetEscapedAndClippedToArea) {
  gp::Figure f;
  f.x = axis("", 0.0, 10.0);
  f.y = axis("", 0.0, 100.0);
  f.legend = false;
  f.series.push_back(series("", {2.0}, {50.0}, gp::SeriesStyle::Markers));
  f.labels.push_back({2.0, 50.0, "q_s = 1.2 MPa <&>", "#d62728", 5.0, -5.0, false});
  f.labels.push_back({20.0, 50.0, "outside", "#000000", 5.0, -5.0, false});   // beyond x max
  f.labels.push_back({NAN, 50.0, "not finite", "#000000", 5.0, -5.0, false});
  const gp::FigureLayout without = gp::layout_figure([&] { gp::Figure g = f; g.labels.clear(); return g; }());
  const gp::FigureLayout with = gp::layout_figure(f);
  EXPECT_EQ(with.x.lo, without.x.lo);
  EXPECT_EQ(with.x.hi, without.x.hi);
  const std::string svg = gp::render_svg(f);
  EXPECT_EQ(xml_problem(svg), "") << svg;
  const gp::PlotArea A = gp::plot_area(f);
  const double ex = A.left + A.width * 0.2 + 5.0, ey = A.top + A.height * 0.5 - 5.0;
  const std::regex re("<text x=\"([0-9.]+)\" y=\"([0-9.]+)\" fill=\"#d62728\">q_s = 1.2 MPa &lt;&amp;&gt;</text>");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, re)) << svg;
  EXPECT_NEAR(std::stod(m[1]), ex, 0.006);
  EXPECT_NEAR(std::stod(m[2]), ey, 0.006);
  EXPECT_EQ(svg.find(">outside<"), std::string::npos);
  EXPECT_EQ(svg.find(">not finite<"), std::string::npos);
  EXPECT_EQ(count(svg, "class=\"labels\""), 1u);
  // No labels: no label group at all.
  f.labels.clear();
  EXPECT_EQ(gp::render_svg(f).find("class=\"labels\""), std::string::npos);
}

}  // namespace
