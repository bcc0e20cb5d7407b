// The whole image -> beta pipeline on synthetic grains of known shape, and the file formats.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "shape/analysis.hpp"
#include "support/scratch.hpp"
#include "shape/report.hpp"
#include "synth.hpp"

using namespace grainlab::shape;
using namespace grainlab::shape::test;

namespace {

// A folder in the process's scratch folder (removed at exit).
std::filesystem::path temp_dir(const std::string& name) { return grainlab::test::scratch_dir("shape", name); }

struct Errors {
  std::vector<double> rel;  // beta_measured / beta_true - 1, one per grain
  double mean() const {
    double s = 0;
    for (double e : rel) s += e;
    return s / rel.size();
  }
  double fraction_within(double tol) const {
    return double(std::count_if(rel.begin(), rel.end(), [&](double e) { return std::abs(e) <= tol; })) / rel.size();
  }
  double max_abs() const {
    double m = 0;
    for (double e : rel) m = std::max(m, std::abs(e));
    return m;
  }
};

// Renders cols x rows grains of one shape at random angles and sub-pixel positions, runs the
// pipeline and pairs each measured grain with the grain drawn nearest to its centroid.
Errors measure_beta(bool ellipse, double minor, double beta, unsigned seed, int cols = 8, int rows = 5) {
  std::mt19937 rng(seed);
  const double major = beta * minor, cell = major + 12;
  auto truth = grid_of_grains(cols, rows, cell, major, minor, ellipse, rng);
  auto img = render(int(cols * cell), int(rows * cell), truth);
  ShapeOptions o;
  auto res = analyse_image(img, o);
  EXPECT_TRUE(res) << (res ? "" : res.error().message);
  Errors e;
  if (!res) return e;
  if (std::getenv("GRAINLAB_SHAPE_VERBOSE"))
    for (const auto& g : res->grains) std::printf("%s beta %.2f L_m %.0f: %.4f (%.2f deg)\n", ellipse ? "ell" : "rect", beta, minor, g.beta / beta - 1, g.orientation_deg);
  EXPECT_EQ(res->grains.size(), truth.size());
  for (const auto& g : res->grains) {
    double bd = 1e30;
    for (const auto& t : truth) {
      const double d = std::hypot(t.cx - g.centroid_x, t.cy - g.centroid_y);
      bd = std::min(bd, d);
    }
    EXPECT_LT(bd, 0.5);
    e.rel.push_back(g.beta / beta - 1.0);
  }
  return e;
}

}  // namespace

// "Grains of at least 30 px" is read as L_m >= 30 px (the short side of the rectangle, the
// minor axis of the ellipse). With a binary image one pixel on the short side is 1/L_m = 3.3 %
// of beta at 30 px, so no estimator can keep every single grain within 2 % there; what holds,
// and what docs/shape.md states: the mean over random angles and sub-pixel positions is
// unbiased within 0.5 %, at least 90 % of grains are within 2 %, every grain is within 1.5/L_m,
// and at L_m >= 60 px every grain is within 2 %.
TEST(ShapePipeline, BetaOfRectanglesAtRandomAngles) {
  unsigned seed = 1;
  for (double beta : {1.0, 1.25, 1.5, 2.0, 3.0}) {
    auto e = measure_beta(false, 30, beta, seed++);
    SCOPED_TRACE(testing::Message() << "rectangle L_m=30 beta=" << beta);
    EXPECT_LT(std::abs(e.mean()), 0.005);
    EXPECT_GE(e.fraction_within(0.02), 0.90);
    EXPECT_LE(e.max_abs(), 1.5 / 30);
  }
  for (double beta : {1.0, 1.5, 3.0}) {
    auto e = measure_beta(false, 60, beta, seed++, 5, 4);
    SCOPED_TRACE(testing::Message() << "rectangle L_m=60 beta=" << beta);
    EXPECT_LE(e.max_abs(), 0.02);
  }
}

// Ellipses: the minimum-area rectangle of an ellipse is 2a x 2b, but its area grows with the
// turn angle phi only as sqrt(1 + (beta^2-1)^2 sin^2(2 phi) / (4 beta^2)): for beta = 1.2 the
// rectangle at 45 degrees is only 1.7 % larger, less than the digitisation noise at 30 px, so
// near-round ellipses are ill-conditioned under the SPEC's definition (docs/shape.md): the
// rectangle may turn and beta read low. Checked here: beta >= 2 as for rectangles; beta = 1.5
// with looser bounds (mean within 1 %, 75 % of grains within 2 %).
TEST(ShapePipeline, BetaOfEllipsesAtRandomAngles) {
  unsigned seed = 100;
  for (double beta : {2.0, 3.0}) {
    auto e = measure_beta(true, 30, beta, seed++);
    SCOPED_TRACE(testing::Message() << "ellipse L_m=30 beta=" << beta);
    EXPECT_LT(std::abs(e.mean()), 0.005);
    EXPECT_GE(e.fraction_within(0.02), 0.90);
    EXPECT_LE(e.max_abs(), 1.5 / 30);
  }
  {
    auto e = measure_beta(true, 30, 1.5, seed++);
    SCOPED_TRACE("ellipse L_m=30 beta=1.5");
    EXPECT_LT(std::abs(e.mean()), 0.01);
    EXPECT_GE(e.fraction_within(0.02), 0.75);
  }
  for (double beta : {2.0, 3.0}) {
    auto e = measure_beta(true, 60, beta, seed++, 5, 4);
    SCOPED_TRACE(testing::Message() << "ellipse L_m=60 beta=" << beta);
    EXPECT_LE(e.max_abs(), 0.02);
  }
  auto disc = measure_beta(true, 40, 1.0, seed++);
  EXPECT_LE(disc.max_abs(), 0.03);  // a disc: a square box up to a pixel
}

TEST(ShapePipeline, OrientationAreaAndDiameterOfKnownRectangle) {
  const double ang = 35.0 * std::numbers::pi / 180.0;
  auto img = render(200, 160, {{false, 100.3, 80.6, 120, 40, ang}});
  auto res = analyse_image(img, {});
  ASSERT_TRUE(res);
  ASSERT_EQ(res->grains.size(), 1u);
  const auto& g = res->grains[0];
  EXPECT_NEAR(g.orientation_deg, 35.0, 0.5);
  EXPECT_NEAR(g.length_major_px, 120, 1.0);
  EXPECT_NEAR(g.length_minor_px, 40, 1.0);
  EXPECT_NEAR(g.area_px, 4800, 4800 * 0.01);  // pixel count ~ area (coverage threshold 0.5)
  EXPECT_NEAR(g.d_eq_px, 2 * std::sqrt(g.area_px / std::numbers::pi), 1e-9);
  EXPECT_NEAR(g.centroid_x, 100.3, 0.1);
  EXPECT_NEAR(g.centroid_y, 80.6, 0.1);
  EXPECT_NEAR(g.convexity, 1.0, 0.01);
  // An L-shaped grain is far from convex: 3 of 4 cells of its hull box, (3/4)/(7/8) of the hull.
  BinaryImage b(60, 60);
  for (int y = 10; y < 50; ++y)
    for (int x = 10; x < 50; ++x) b.at(x, y) = (x < 30 || y >= 30);
  auto L = label_components(b);
  auto shapes = measure_grains(L);
  ASSERT_EQ(shapes.size(), 1u);
  EXPECT_NEAR(shapes[0].convexity, 1200.0 / 1400.0, 0.01);
}

TEST(ShapePipeline, HolesAreFilledSpecksAndBorderGrainsDropped) {
  std::vector<SynthGrain> g{{true, 40, 40, 50, 30, 0.4, true}, {false, 110, 45, 40, 26, 1.1, true},
                            {true, 80, 100, 48, 26, 2.0}};
  g.push_back({true, 3, 60, 30, 20, 0.0});    // cut by the left border
  g.push_back({true, 150, 20, 4, 3, 0.0});    // a speck (about 9 px)
  g.push_back({false, 140, 110, 5, 5, 0.0});  // a speck (about 25 px)
  auto img = render(170, 140, g);
  auto res = analyse_image(img, {});  // min area 50 px
  ASSERT_TRUE(res);
  ASSERT_EQ(res->grains.size(), 3u);
  EXPECT_EQ(res->cleaning.dropped_small, 2);
  EXPECT_EQ(res->cleaning.dropped_border, 1);
  EXPECT_GT(res->holes_filled_px, 0);
  // The grains with holes have the area of the filled outline.
  for (const auto& s : res->grains) {
    const SynthGrain* t = nullptr;
    for (const auto& c : g)
      if (std::hypot(c.cx - s.centroid_x, c.cy - s.centroid_y) < 2) t = &c;
    ASSERT_NE(t, nullptr);
    const double area = t->ellipse ? std::numbers::pi * t->major * t->minor / 4 : t->major * t->minor;
    EXPECT_NEAR(s.area_px, area, 0.015 * area);
    EXPECT_NEAR(s.beta, t->major / t->minor, 0.04 * t->major / t->minor);
  }
  // A larger minimum area removes the smaller grain too.
  ShapeOptions o;
  o.min_area_px = 1010;  // between the areas 980 (last ellipse) and 1040 (the rectangle)
  auto big = analyse_image(img, o);
  ASSERT_TRUE(big);
  EXPECT_EQ(big->grains.size(), 2u);
}

TEST(ShapePipeline, SixteenBitPngRoundTripAndSameResultAs8Bit) {
  std::mt19937 rng(9);
  auto truth = grid_of_grains(3, 2, 80, 60, 35, true, rng);
  auto img16 = render(240, 160, truth, 16);
  auto dir = temp_dir("png16");
  ASSERT_TRUE(write_png(img16, dir / "g16.png"));
  auto back = read_image(dir / "g16.png");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->bit_depth, 16);
  EXPECT_EQ(back->max_value, 65535);
  EXPECT_EQ(back->pixels, img16.pixels);
  auto r16 = analyse_image(*back, {});
  auto r8 = analyse_image(render(240, 160, truth, 8), {});
  ASSERT_TRUE(r16 && r8);
  ASSERT_EQ(r16->grains.size(), 6u);
  ASSERT_EQ(r8->grains.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(r16->grains[i].beta, r8->grains[i].beta, 0.02);
  std::filesystem::remove_all(dir);
}

TEST(ShapePipeline, JpegAndColourInput) {
  std::mt19937 rng(11);
  auto truth = grid_of_grains(3, 2, 80, 60, 30, false, rng);
  auto grey = render(240, 160, truth, 8, /*dark_grains=*/true);
  auto dir = temp_dir("jpeg");
  // Colour: the grey image in the green channel only, read back as luma 0.587 G.
  RgbImage colour(grey.width, grey.height);
  for (std::size_t i = 0; i < grey.pixels.size(); ++i) colour.rgb[3 * i + 1] = static_cast<std::uint8_t>(grey.pixels[i]);
  ASSERT_TRUE(write_png(colour, dir / "c.png"));
  auto c = read_image(dir / "c.png");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->at(0, 0), std::lround(0.587 * grey.at(0, 0)));
  ASSERT_TRUE(write_jpeg(grey, dir / "g.jpg", 92));
  ASSERT_TRUE(write_jpeg(colour, dir / "c.jpeg", 92));
  auto base = analyse_image(grey, {});
  ASSERT_TRUE(base);
  for (const char* name : {"c.png", "g.jpg", "c.jpeg"}) {
    SCOPED_TRACE(name);
    auto img = read_image(dir / name);
    ASSERT_TRUE(img) << img.error().message;
    auto r = analyse_image(*img, {}, name);
    ASSERT_TRUE(r);
    EXPECT_FALSE(r->phase.grains_bright);  // dark grains on a bright background
    ASSERT_EQ(r->grains.size(), 6u);
    for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(r->grains[i].beta, base->grains[i].beta, 0.03);
  }
  std::filesystem::remove_all(dir);
}

TEST(ShapePipeline, UnreadableAndEmptyImagesGiveClearErrors) {
  auto dir = temp_dir("bad");
  auto msg = [](const grainlab::Expected<GreyImage>& r) { return r ? std::string() : r.error().message; };
  EXPECT_NE(msg(read_image(dir / "missing.png")).find("no such file"), std::string::npos);
  { std::ofstream(dir / "empty.png"); }
  EXPECT_NE(msg(read_image(dir / "empty.png")).find("empty file"), std::string::npos);
  { std::ofstream(dir / "text.png") << "this is not an image\n"; }
  EXPECT_NE(msg(read_image(dir / "text.png")).find("not a PNG or JPEG"), std::string::npos);
  // A PNG cut in half and a JPEG cut in half.
  auto img = render(100, 80, {{true, 50, 40, 40, 20, 0.5}});
  ASSERT_TRUE(write_png(img, dir / "full.png"));
  ASSERT_TRUE(write_jpeg(img, dir / "full.jpg"));
  for (const char* n : {"full.png", "full.jpg"}) {
    std::ifstream in(dir / n, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    const std::string cut = std::string("cut_") + n;
    std::ofstream(dir / cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    auto r = read_image(dir / cut);
    ASSERT_FALSE(r) << cut;
    EXPECT_NE(r.error().message.find(cut), std::string::npos);
    EXPECT_NE(r.error().message.find("unreadable"), std::string::npos);
  }
  // Uniform (blank) image: an error, not zero grains.
  GreyImage blank(50, 40);
  std::fill(blank.pixels.begin(), blank.pixels.end(), 128);
  auto r = analyse_image(blank, {}, "blank.png");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("blank.png"), std::string::npos);
  EXPECT_NE(r.error().message.find("uniform"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(ShapeReport, SummaryHistogramAndCsv) {
  const std::vector<double> b{1.05, 1.1, 1.2, 1.4, 1.5, 2.5};
  auto s = summarise(b, {40, 40, 20, 40, 40, 40});
  EXPECT_EQ(s.count, 6);
  EXPECT_NEAR(s.beta_mean, (1.05 + 1.1 + 1.2 + 1.4 + 1.5 + 2.5) / 6, 1e-12);
  EXPECT_NEAR(s.beta_median, 1.3, 1e-12);
  EXPECT_NEAR(s.fraction_beta_1_to_1_4, 4.0 / 6, 1e-12);  // 1.4 itself counts
  EXPECT_EQ(s.count_minor_below_30px, 1);
  auto h = beta_histogram(b, 0.1);
  ASSERT_EQ(h.edges.size(), h.counts.size() + 1);
  EXPECT_DOUBLE_EQ(h.edges.front(), 1.0);
  EXPECT_NEAR(h.edges.back(), 2.5, 1e-9);  // bins up to the largest beta (at least 2.0)
  int total = 0;
  for (int c : h.counts) total += c;
  EXPECT_EQ(total, 6);
  EXPECT_EQ(h.counts[0], 1);  // [1.0, 1.1): 1.05
  EXPECT_EQ(h.counts[1], 1);  // [1.1, 1.2): 1.1
  EXPECT_EQ(h.counts.back(), 1);  // 2.5 goes in the last, closed bin
  EXPECT_NEAR(h.cumulative_percent.back(), 100.0, 1e-12);

  auto img = render(120, 90, {{false, 40, 40, 40, 20, 0.3}, {true, 85, 50, 30, 24, 1.0}});
  auto res = analyse_image(img, {}, "two,grains.png");
  ASSERT_TRUE(res);
  auto csv = grains_csv({*res}, 0.01);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "image,grain,x_px,y_px,area_px,d_eq_px,L_M_px,L_m_px,beta,orientation_deg,convexity,hull_area_px,"
            "area_mm2,d_eq_mm,L_M_mm,L_m_mm");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);
  EXPECT_NE(csv.find("\"two,grains.png\",1,"), std::string::npos);
  auto no_mm = grains_csv({*res}, std::nullopt);
  EXPECT_EQ(no_mm.find("_mm"), std::string::npos);
  auto fig = beta_figure(beta_histogram({res->grains[0].beta, res->grains[1].beta}), 2);
  ASSERT_EQ(fig.bars.size(), 1u);
  ASSERT_EQ(fig.series.size(), 1u);
  EXPECT_TRUE(fig.series[0].on_secondary_y);
  EXPECT_DOUBLE_EQ(fig.series[0].y.back(), 100.0);
}

TEST(ShapeReport, FigureRendersToSvg) {
  auto fig = beta_figure(beta_histogram({1.1, 1.2, 1.25, 1.6}), 4);
  const std::string svg = grainlab::plot::render_svg(fig);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
}

TEST(ShapeReport, OverlayDrawsOutlinesRectanglesAndExcludedGrains) {
  auto img = render(160, 100, {{true, 60, 50, 60, 30, 0.5}, {true, 2, 50, 30, 20, 0.0}});
  auto res = analyse_image(img, {});
  ASSERT_TRUE(res);
  ASSERT_EQ(res->grains.size(), 1u);
  auto ov = overlay_image(img, *res);
  ASSERT_EQ(ov.width, 160);
  const auto& g = res->grains[0];
  int green = 0;
  for (const auto& p : g.outline) {
    const auto* c = ov.at(p.x, p.y);
    green += c[1] > 200 && c[0] < 100;
  }
  EXPECT_EQ(green, int(g.outline.size()));  // the outline is drawn over the rectangle
  const auto& k = g.rectangle.corners[0];
  const auto* c = ov.at(int(std::lround(k.x)), int(std::lround(k.y)));
  EXPECT_GT(c[0], 200);
  EXPECT_LT(c[1], 100);
  const auto* blue = ov.at(1, 50);  // inside the border grain
  EXPECT_GT(blue[2], blue[0] + 50);
  auto dir = temp_dir("overlay");
  ASSERT_TRUE(write_png(ov, dir / "overlay.png"));
  auto back = read_image(dir / "overlay.png");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->width, 160);
  std::filesystem::remove_all(dir);
}
