// Grading curves: characteristic sizes against analytic and hand-computed values, families,
// sieve CSV parsing and its errors.
#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "grading/grading.hpp"

namespace gg = grainlab::grading;

namespace {
gg::GradingCurve curve(std::vector<double> d, std::vector<double> p) {
  auto c = gg::GradingCurve::from_points(std::move(d), std::move(p));
  EXPECT_TRUE(c.has_value()) << c.error().message;
  return *c;
}
std::string error_of(std::string_view csv) {
  auto c = gg::parse_sieve_csv(csv, "test.csv");
  EXPECT_FALSE(c.has_value());
  return c ? std::string{} : c.error().message;
}
}  // namespace

// A log-linear curve P = ln(d/a)/ln(b/a) has d_x = a·(b/a)^(x/100) exactly; the log-linear
// interpolation of SPEC §2 must reproduce it to rounding (tolerance 1e-12 relative).
TEST(GradingCharacteristics, LogLinearTextbookCurve) {
  const double a = 0.1e-3, b = 10e-3;  // two decades
  const auto c = curve({a, b}, {0.0, 1.0});
  const auto ch = c.characteristics();
  auto dx = [&](double x) { return a * std::pow(b / a, x); };
  EXPECT_NEAR(ch.d10 / dx(0.1), 1.0, 1e-12);
  EXPECT_NEAR(ch.d30 / dx(0.3), 1.0, 1e-12);
  EXPECT_NEAR(ch.d50 / dx(0.5), 1.0, 1e-12);  // = 1 mm
  EXPECT_NEAR(ch.d60 / dx(0.6), 1.0, 1e-12);
  EXPECT_NEAR(ch.cu, std::pow(100.0, 0.5), 1e-10);  // (b/a)^(0.6−0.1) = 10
  EXPECT_NEAR(ch.cc, std::pow(100.0, -0.1), 1e-12);  // (b/a)^(0.6−0.6−0.1)
  // Extra nodes on the same line change nothing.
  const auto c3 = curve({a, 1e-3, b}, {0.0, 0.5, 1.0});
  EXPECT_NEAR(c3.characteristics().d10 / ch.d10, 1.0, 1e-12);
  EXPECT_NEAR(c.passing_at(1e-3), 0.5, 1e-12);
  EXPECT_EQ(c.passing_at(0.5 * a), 0.0);
  EXPECT_EQ(c.passing_at(2 * b), 1.0);
}

// A three-point textbook sieve curve, values by hand: between (0.2 mm, 0) and (0.6 mm, 40 %):
// d10 = 0.2·3^(10/40) = 0.26321 mm, d30 = 0.2·3^(30/40) = 0.45590 mm; between (0.6, 40 %) and
// (2 mm, 100 %): d50 = 0.6·(10/3)^(10/60), d60 = 0.6·(10/3)^(20/60).
TEST(GradingCharacteristics, ThreePointSieveCurveByHand) {
  const auto c = curve({0.2e-3, 0.6e-3, 2e-3}, {0.0, 0.4, 1.0});
  const auto ch = c.characteristics();
  EXPECT_NEAR(ch.d10 * 1e3, 0.2 * std::pow(3.0, 0.25), 1e-12);
  EXPECT_NEAR(ch.d30 * 1e3, 0.2 * std::pow(3.0, 0.75), 1e-12);
  EXPECT_NEAR(ch.d50 * 1e3, 0.6 * std::pow(10.0 / 3.0, 1.0 / 6.0), 1e-12);
  EXPECT_NEAR(ch.d60 * 1e3, 0.6 * std::pow(10.0 / 3.0, 1.0 / 3.0), 1e-12);
  EXPECT_NEAR(ch.cu, ch.d60 / ch.d10, 1e-15);
  EXPECT_NEAR(std::pow(10.0 / 3.0, 1.0 / 3.0) * 3.0 / std::pow(3.0, 0.25), ch.cu, 1e-12);
}

// The real Hostun sieve curve (diameter in m, fraction passing). Expected values computed
// independently (Python, the same log-linear rule, from the file): d10 = 0.254600 mm,
// d30 = 0.287474 mm, d50 = 0.330041 mm, d60 = 0.352009 mm, Cu = 1.38260, Cc = 0.92211.
// d50 by hand: t = (0.5 − 0.299445)/(0.521257 − 0.299445) = 0.90417 between 0.287364 and
// 0.334920 mm → 0.287364·(0.334920/0.287364)^0.90417 = 0.33004 mm. Tolerance 1e-5 relative.
TEST(GradingCharacteristics, HostunSieveCurve) {
  const std::filesystem::path f = std::filesystem::path(GRAINLAB_SHARED_DATA_DIR) / "hostun_psd.csv";
  if (!std::filesystem::exists(f)) GTEST_SKIP() << "no " << f;
  auto c = gg::read_sieve_csv(f);
  ASSERT_TRUE(c.has_value()) << c.error().message;
  const auto ch = c->characteristics();
  EXPECT_NEAR(ch.d10 * 1e3 / 0.2546001171, 1.0, 1e-5);
  EXPECT_NEAR(ch.d30 * 1e3 / 0.2874740399, 1.0, 1e-5);
  EXPECT_NEAR(ch.d50 * 1e3 / 0.3300405711, 1.0, 1e-5);
  EXPECT_NEAR(ch.d60 * 1e3 / 0.3520091575, 1.0, 1e-5);
  EXPECT_NEAR(ch.cu / 1.382596212, 1.0, 1e-5);
  EXPECT_NEAR(ch.cc / 0.9221141861, 1.0, 1e-5);
  EXPECT_NEAR(ch.d_min, 7.48358e-5, 1e-12);
  EXPECT_NEAR(ch.d_max, 0.000848674, 1e-12);
}

// Families hit the requested d50 and Cu: log-linear analytically (d_min = d50/Cu,
// d_max = d50·Cu, Cc = Cu^−0.2), lognormal by construction (exact nodes), to 1e-9 relative.
TEST(GradingFamilies, LogLinearAndLognormalHitTargets) {
  for (double cu : {1.1, 1.4, 2.5, 5.0, 10.0, 20.0}) {
    gg::FamilyDef def;
    def.d50_m = 0.9e-3;
    def.cu = cu;
    def.family = gg::Family::LogLinear;
    auto ll = gg::make_grading(def);
    ASSERT_TRUE(ll.has_value()) << ll.error().message;
    const auto a = ll->characteristics();
    EXPECT_NEAR(a.d50 / 0.9e-3, 1.0, 1e-12);
    EXPECT_NEAR(a.cu / cu, 1.0, 1e-12);
    EXPECT_NEAR(a.cc / std::pow(cu, -0.2), 1.0, 1e-12);
    EXPECT_NEAR(a.d_min / (0.9e-3 / cu), 1.0, 1e-12);
    EXPECT_NEAR(a.d_max / (0.9e-3 * cu), 1.0, 1e-12);
    def.family = gg::Family::Lognormal;
    auto ln = gg::make_grading(def);
    ASSERT_TRUE(ln.has_value()) << ln.error().message;
    const auto b = ln->characteristics();
    EXPECT_NEAR(b.d50 / 0.9e-3, 1.0, 1e-9) << cu;
    EXPECT_NEAR(b.cu / cu, 1.0, 1e-9) << cu;
  }
}

// Lognormal between the nodes follows the truncated normal CDF: check P at d = e^μ·e^{σ z}
// for a z between nodes against Φ, with the tabulation error bound (Δz²/8·max|φ'| ≈ 1e-4).
TEST(GradingFamilies, LognormalFollowsNormalCdf) {
  gg::FamilyDef def;
  def.family = gg::Family::Lognormal;
  def.d50_m = 1e-3;
  def.cu = 3.0;
  auto c = gg::make_grading(def);
  ASSERT_TRUE(c.has_value());
  const double zl = -3, zh = 3;
  const double a = gg::normal_cdf(zl), b = gg::normal_cdf(zh);
  const double z60 = gg::normal_quantile(a + 0.6 * (b - a)), z10 = gg::normal_quantile(a + 0.1 * (b - a));
  const double sigma = std::log(3.0) / (z60 - z10);
  for (double z : {-2.5, -1.234, 0.0, 0.77, 2.9}) {
    const double d = 1e-3 * std::exp(sigma * z);  // μ = ln d50 (symmetric truncation)
    EXPECT_NEAR(c->passing_at(d), (gg::normal_cdf(z) - a) / (b - a), 1e-4) << z;
  }
}

TEST(GradingFamilies, TruncatedLognormal) {
  gg::FamilyDef def;
  def.family = gg::Family::Lognormal;
  def.d50_m = 0.9e-3;
  def.cu = 2.5;
  def.d_max_m = 2e-3;
  def.d_min_m = 0.2e-3;
  auto c = gg::make_grading(def);
  ASSERT_TRUE(c.has_value()) << c.error().message;
  const auto ch = c->characteristics();
  EXPECT_NEAR(ch.d50 / 0.9e-3, 1.0, 1e-9);
  EXPECT_NEAR(ch.cu / 2.5, 1.0, 1e-9);
  EXPECT_NEAR(ch.d_max, 2e-3, 1e-12);
  EXPECT_NEAR(ch.d_min, 0.2e-3, 1e-12);
  // Too tight: Cu can be at most sqrt(d_max/d_min) = sqrt(10) = 3.16.
  def.cu = 4.0;
  auto bad = gg::make_grading(def);
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().message.find("cannot reach Cu"), std::string::npos);
  def.family = gg::Family::LogLinear;
  EXPECT_FALSE(gg::make_grading(def).has_value());  // truncation is lognormal-only
}

TEST(GradingFamilies, NormalQuantileInvertsCdf) {
  for (double p : {1e-10, 0.001, 0.02425, 0.1, 0.5, 0.6, 0.9, 0.999}) {
    EXPECT_NEAR(gg::normal_cdf(gg::normal_quantile(p)) / p, 1.0, 1e-12) << p;
  }
  EXPECT_NEAR(gg::normal_quantile(0.975), 1.959963984540054, 1e-12);  // tabulated
  EXPECT_FALSE(gg::parse_family("gaussian").has_value());
  EXPECT_EQ(gg::parse_family("Log-Linear").value(), gg::Family::LogLinear);
}

TEST(GradingCurve, RejectsBadPoints) {
  EXPECT_FALSE(gg::GradingCurve::from_points({1e-3, 1e-3}, {0, 1}).has_value());
  EXPECT_FALSE(gg::GradingCurve::from_points({1e-3, 2e-3, 3e-3}, {0, 0.6, 0.5}).has_value());
  EXPECT_FALSE(gg::GradingCurve::from_points({0.0, 1e-3}, {0, 1}).has_value());
  EXPECT_FALSE(gg::GradingCurve::from_points({1e-3, 2e-3}, {0.1, 1}).has_value());
  EXPECT_FALSE(gg::GradingCurve::from_points({1e-3, 2e-3}, {0, 0.9}).has_value());
  // Coarse-to-fine order is accepted.
  auto c = gg::GradingCurve::from_points({2e-3, 1e-3}, {1, 0});
  ASSERT_TRUE(c.has_value());
  EXPECT_DOUBLE_EQ(c->d_min(), 1e-3);
}

TEST(GradingSieveCsv, ReadsUnitsAndOrders) {
  auto a = gg::parse_sieve_csv("size_mm,percent_passing\n2,100\n1,60\n0.5,20\n0.25,0\n", "a.csv");
  ASSERT_TRUE(a.has_value()) << a.error().message;
  auto b = gg::parse_sieve_csv("# comment\n\ndiameter_m,fraction_passing\r\n0.00025,0\r\n0.0005,0.2\r\n0.001,0.6\r\n0.002,1\r\n", "b.csv");
  ASSERT_TRUE(b.has_value()) << b.error().message;
  EXPECT_NEAR(a->characteristics().d50, b->characteristics().d50, 1e-15);
  auto c = gg::parse_sieve_csv("sieve,size_um,passing_percent,note\n1,250,0,x\n2,2000,100,y\n", "c.csv");
  ASSERT_TRUE(c.has_value()) << c.error().message;
  EXPECT_NEAR(c->d_max(), 2e-3, 1e-15);
  // Round trip through curve_to_csv.
  auto r = gg::parse_sieve_csv(gg::curve_to_csv(*a), "r.csv");
  ASSERT_TRUE(r.has_value()) << r.error().message;
  EXPECT_NEAR(r->characteristics().cu / a->characteristics().cu, 1.0, 1e-8);
}

TEST(GradingSieveCsv, ErrorsNameLineAndColumn) {
  std::string e = error_of("size_mm,percent_passing\n0.25,0\n0.5,30\n1,20\n2,100\n");
  EXPECT_NE(e.find("test.csv:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("column 2"), std::string::npos) << e;
  EXPECT_NE(e.find("decreases"), std::string::npos) << e;

  e = error_of("size_mm,percent_passing\n0.25,5\n2,100\n");
  EXPECT_NE(e.find("test.csv:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("does not reach 0"), std::string::npos) << e;

  e = error_of("size_mm,percent_passing\n0.25,0\n2,95\n");
  EXPECT_NE(e.find("test.csv:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("does not reach 100"), std::string::npos) << e;

  e = error_of("size_mm,percent_passing\n0,0\n2,100\n");
  EXPECT_NE(e.find("test.csv:2: column 1"), std::string::npos) << e;
  EXPECT_NE(e.find("> 0"), std::string::npos) << e;

  e = error_of("size_mm,percent_passing\n0.25,0\n-1,100\n");
  EXPECT_NE(e.find("test.csv:3: column 1"), std::string::npos) << e;

  e = error_of("size_mm,percent_passing\n0.25,0\n2,abc\n");
  EXPECT_NE(e.find("test.csv:3: column 2"), std::string::npos) << e;
  EXPECT_NE(e.find("'abc'"), std::string::npos) << e;

  e = error_of("mm,passing\n0.25,0\n2,100\n");
  EXPECT_NE(e.find("test.csv:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("bad header"), std::string::npos) << e;

  e = error_of("size_inch,percent_passing\n");
  EXPECT_NE(e.find("test.csv:1: column 1"), std::string::npos) << e;

  e = error_of("size_mm,percent_passing\n0.25,0\n0.25,100\n");
  EXPECT_NE(e.find("test.csv:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("monotonic"), std::string::npos) << e;

  e = error_of("size_mm,percent_passing\n0.25,0\n2,140\n");
  EXPECT_NE(e.find("test.csv:3: column 2"), std::string::npos) << e;

  e = error_of("size_mm,percent_passing\n0.25\n");
  EXPECT_NE(e.find("test.csv:2:"), std::string::npos) << e;

  auto missing = gg::read_sieve_csv("/nonexistent/grading.csv");
  ASSERT_FALSE(missing.has_value());
  EXPECT_NE(missing.error().message.find("/nonexistent/grading.csv"), std::string::npos);
}

// The shipped example gradings: each file's Cu and d50 match its name (d50 = 0.9 mm) within
// the rounding of the file (1e-5 relative).
TEST(GradingExamples, StudyGradingsMatchTheirDefinition) {
  const std::filesystem::path dir = std::filesystem::path(GRAINLAB_SOURCE_DIR) / "examples" / "gradings";
  const std::pair<const char*, double> files[] = {{"cu_1.1.csv", 1.1}, {"cu_1.4.csv", 1.4},
                                                  {"cu_2.5.csv", 2.5}, {"cu_5.csv", 5.0},
                                                  {"cu_10.csv", 10.0}, {"cu_20.csv", 20.0}};
  for (const auto& [name, cu] : files) {
    auto c = gg::read_sieve_csv(dir / name);
    ASSERT_TRUE(c.has_value()) << c.error().message;
    const auto ch = c->characteristics();
    EXPECT_NEAR(ch.cu / cu, 1.0, 1e-5) << name;
    EXPECT_NEAR(ch.d50 / 0.9e-3, 1.0, 1e-5) << name;
    EXPECT_NEAR(ch.d_min / (0.9e-3 / cu), 1.0, 1e-5) << name;  // log-linear family
    EXPECT_NEAR(ch.d_max / (0.9e-3 * cu), 1.0, 1e-5) << name;
  }
}

// Sets of spheres by mass: a monodisperse set; two sizes with known mass split.
TEST(GradingRealised, MassBasedCurveOfSets) {
  const std::vector<double> mono(10, 1e-3);
  const auto m = gg::realised_characteristics(mono);
  EXPECT_DOUBLE_EQ(m.d50, 1e-3);
  EXPECT_DOUBLE_EQ(m.cu, 1.0);
  // 8 spheres of 1 mm and 1 of 2 mm: equal masses (8·1³ = 1·2³), so P jumps 0 → 0.5 → 1.
  std::vector<double> two(8, 1e-3);
  two.push_back(2e-3);
  const auto r = gg::realised_curve(two);
  ASSERT_EQ(r.d_m.size(), 2u);
  EXPECT_DOUBLE_EQ(r.passing[0], 0.5);
  EXPECT_DOUBLE_EQ(r.passing[1], 1.0);
  // Mid-point plotting positions 0.25 at 1 mm and 0.75 at 2 mm: d50 = sqrt(1·2) mm.
  EXPECT_NEAR(gg::realised_characteristics(two).d50, std::sqrt(2.0) * 1e-3, 1e-15);
  // KS distance to the log-linear 1–2 mm curve: the target passes 0.5 at sqrt(2) mm; the
  // set is 0 just below 1 mm (target 0), 0.5 on [1, 2) and 1 from 2 mm: the worst is 0.5 at
  // d → 1 mm⁺ and d → 2 mm⁻.
  const auto t = curve({1e-3, 2e-3}, {0, 1});
  EXPECT_NEAR(gg::max_passing_difference(t, two), 0.5, 1e-12);
}

// Extra nodes on a log-linear segment leave the curve unchanged (P and d_x to rounding).
TEST(GradingCurve, ExtraPointsDoNotChangeTheCurve) {
  const auto c = curve({0.36e-3, 0.6e-3, 2.25e-3}, {0.0, 0.3, 1.0});
  const auto t = c.with_points_at({0.1e-3, 0.4e-3, 0.5e-3, 0.6e-3, 1e-3, 2e-3, 5e-3});
  EXPECT_EQ(t.diameters().size(), 3u + 4u);  // 0.4, 0.5, 1, 2 inside; 0.6 already a node
  for (double d : {0.37e-3, 0.45e-3, 0.8e-3, 1.7e-3}) EXPECT_NEAR(t.passing_at(d), c.passing_at(d), 1e-14);
  EXPECT_NEAR(t.characteristics().cu / c.characteristics().cu, 1.0, 1e-13);
}

namespace {
// True when the text holds nothing a terminal would act on: no control bytes but LF and tab, no
// C1 control, no byte outside valid UTF-8.
bool terminal_safe(const std::string& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7F) return false;
    if (c >= 0x80) {
      const std::size_t n = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 ? 2 : 0;
      if (n == 0 || i + n > s.size()) return false;
      for (std::size_t k = 1; k < n; ++k)
        if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return false;
      if (c == 0xC2 && static_cast<unsigned char>(s[i + 1]) < 0xA0) return false;
      i += n - 1;
    }
  }
  return true;
}
}  // namespace

// A binary file given as a sieve table is refused with its name, the first binary byte and what
// was expected, and none of its bytes reaches the message.
TEST(GradingSieveCsv, BinaryFileIsRefusedWithoutEchoingIt) {
  const std::string png("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\x1b[2J", 20);
  std::string e = error_of(png);
  EXPECT_EQ(e,
            "test.csv: binary data at byte 7 (0x1A): expected a text CSV sieve table (a header such as "
            "size_mm,percent_passing, then one row per sieve)");
  e =
      error_of(std::string("size_mm,percent_passing\n0.25,0\n2,1\0"
                           "00\n",
                           38));
  EXPECT_NE(e.find("test.csv: binary data at byte 35 (0x00)"), std::string::npos) << e;
  e =
      error_of(std::string("\xFF\xFE"
                           "s\0i\0",
                           6));
  EXPECT_NE(e.find("test.csv: UTF-16 text"), std::string::npos) << e;
  // Text that is not UTF-8 (Latin-1 'µ', 0xB5) or holds a C1 control is quoted escaped.
  e = error_of("size_\xB5m,percent_passing\n250,0\n2000,100\n");
  EXPECT_NE(e.find("test.csv:1: column 1 ('size_\\xB5m'): unknown size unit '\\xB5m'"), std::string::npos) << e;
  EXPECT_TRUE(terminal_safe(e)) << e;
  e = error_of(
      "size_mm,percent_passing\n0.25,0\n2,1\xC2\x9B"
      "31m\n");
  EXPECT_NE(e.find("got '1\\u009B31m'"), std::string::npos) << e;
  EXPECT_TRUE(terminal_safe(e)) << e;
  e = error_of("mm\xFF,passing\n0.25,0\n");
  EXPECT_NE(e.find("bad header 'mm\\xFF,passing'"), std::string::npos) << e;
  EXPECT_TRUE(terminal_safe(e)) << e;
}
