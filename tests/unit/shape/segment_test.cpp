// Binarisation, phase choice, hole filling, labelling, distance transform and separation.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "shape/analysis.hpp"
#include "shape/segment.hpp"
#include "synth.hpp"

using namespace grainlab::shape;
using namespace grainlab::shape::test;

TEST(ShapeSegment, OtsuSplitsTwoLevelsAndRejectsUniform) {
  GreyImage img(10, 10);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = i < 30 ? 200 : 40;
  auto t = otsu_threshold(img);
  ASSERT_TRUE(t);
  EXPECT_GE(*t, 40);
  EXPECT_LT(*t, 200);
  GreyImage flat(5, 5);
  std::fill(flat.pixels.begin(), flat.pixels.end(), 77);
  auto bad = otsu_threshold(flat);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("uniform"), std::string::npos);
}

TEST(ShapeSegment, OtsuMatchesExhaustiveBetweenClassVariance) {
  // Oracle: evaluate the between-class variance at every level directly.
  std::mt19937 rng(3);
  std::normal_distribution<double> a(60, 12), b(170, 20);
  GreyImage img(64, 64);
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    img.pixels[i] = static_cast<std::uint16_t>(std::clamp(std::lround(i % 3 ? a(rng) : b(rng)), 0L, 255L));
  auto t = otsu_threshold(img);
  ASSERT_TRUE(t);
  double best = -1;
  int best_t = -1;
  for (int k = 0; k < 255; ++k) {
    double n0 = 0, n1 = 0, s0 = 0, s1 = 0;
    for (auto p : img.pixels) (p <= k ? (n0 += 1, s0 += p) : (n1 += 1, s1 += p));
    if (!n0 || !n1) continue;
    const double v = n0 * n1 * std::pow(s0 / n0 - s1 / n1, 2);
    if (v > best) best = v, best_t = k;
  }
  EXPECT_EQ(*t, best_t);
}

TEST(ShapeSegment, GrainPhaseIsTheOneOffTheBorderAndInvertFlipsIt) {
  std::vector<SynthGrain> g{{false, 20, 20, 16, 10, 0.3}, {true, 45, 40, 20, 12, 1.0}};
  for (bool dark : {false, true}) {
    auto img = render(64, 64, g, 8, dark);
    auto b = binarise(img, {});
    ASSERT_TRUE(b);
    EXPECT_EQ(b->grains_bright, !dark);
    EXPECT_EQ(b->grains.at(20, 20), 1);
    EXPECT_EQ(b->grains.at(2, 2), 0);
    BinariseOptions inv;
    inv.invert = true;
    auto bi = binarise(img, inv);
    ASSERT_TRUE(bi);
    EXPECT_EQ(bi->grains_bright, dark);
    EXPECT_EQ(bi->grains.at(2, 2), 1);
  }
  // A fixed threshold (fraction of full scale) gives the same mask here as Otsu.
  auto img = render(64, 64, g);
  BinariseOptions fixed;
  fixed.threshold = 0.5;
  auto a = binarise(img, {}), b = binarise(img, fixed);
  ASSERT_TRUE(a && b);
  EXPECT_FALSE(b->otsu);
  EXPECT_DOUBLE_EQ(b->threshold_level, 127.5);
  EXPECT_EQ(a->grains.v, b->grains.v);
}

TEST(ShapeSegment, FillHolesKeepsBorderConnectedBackground) {
  BinaryImage b(9, 7);
  for (int y = 1; y <= 5; ++y)
    for (int x = 1; x <= 5; ++x) b.at(x, y) = (x == 1 || x == 5 || y == 1 || y == 5);  // a ring
  b.at(7, 3) = 1;
  b.at(6, 3) = 0;
  fill_holes(b);
  for (int y = 1; y <= 5; ++y)
    for (int x = 1; x <= 5; ++x) EXPECT_EQ(b.at(x, y), 1) << x << "," << y;
  EXPECT_EQ(b.at(0, 0), 0);
  EXPECT_EQ(b.at(6, 3), 0);
  // A hole that leaks through a diagonal gap (4-connected background cannot pass it) is a hole.
  BinaryImage d(5, 5);
  d.at(1, 1) = d.at(2, 1) = d.at(3, 1) = d.at(1, 2) = d.at(3, 2) = d.at(1, 3) = d.at(2, 3) = 1;
  d.at(4, 4) = 0;  // (3,3) is background, touches (3,2)/(2,3) and the outside only diagonally
  d.at(3, 3) = 0;
  fill_holes(d);
  EXPECT_EQ(d.at(2, 2), 1);
}

TEST(ShapeSegment, LabelsAreEightConnected) {
  BinaryImage b(6, 4);
  b.at(0, 0) = b.at(1, 1) = b.at(2, 2) = 1;  // a diagonal: one grain
  b.at(5, 0) = b.at(5, 1) = 1;               // a second grain
  b.at(4, 3) = 1;                            // a third, touching nothing
  auto L = label_components(b);
  EXPECT_EQ(L.count, 3);
  EXPECT_EQ(L.at(0, 0), L.at(2, 2));
  EXPECT_EQ(L.at(0, 0), 1);  // numbered in raster order
  EXPECT_EQ(L.at(5, 0), 2);
  EXPECT_EQ(L.at(4, 3), 3);
}

TEST(ShapeSegment, DistanceTransformMatchesBruteForce) {
  std::mt19937 rng(5);
  BinaryImage b(23, 17);
  for (auto& v : b.v) v = rng() % 5 != 0;
  const auto d = distance_transform(b);
  for (int y = 0; y < b.height; ++y)
    for (int x = 0; x < b.width; ++x) {
      double best = 1e9;
      for (int yy = -1; yy <= b.height; ++yy)
        for (int xx = -1; xx <= b.width; ++xx) {
          const bool outside = xx < 0 || yy < 0 || xx >= b.width || yy >= b.height;
          if (outside || !b.at(xx, yy)) best = std::min(best, std::hypot(double(xx - x), double(yy - y)));
        }
      if (!b.at(x, y)) best = 0;
      ASSERT_NEAR(d[y * b.width + x], best, 1e-5) << x << "," << y;
    }
}

TEST(ShapeSegment, WatershedSeparatesTwoTouchingDiscsOnly) {
  // Two discs of radius 20 whose centres are 36 px apart: they overlap over a neck of width
  // 2 sqrt(20^2 - 18^2) = 17.4 px, so the depth is 20 - 8.7 = 11.3 px.
  std::vector<SynthGrain> g{{true, 50, 50, 40, 40, 0}, {true, 86, 50, 40, 40, 0}};
  auto img = render(140, 100, g);
  ShapeOptions o;
  auto merged = analyse_image(img, o);
  ASSERT_TRUE(merged);
  ASSERT_EQ(merged->grains.size(), 1u);
  EXPECT_NEAR(merged->grains[0].beta, 76.0 / 40.0, 0.05);
  o.separate = true;
  auto split = analyse_image(img, o);
  ASSERT_TRUE(split);
  ASSERT_EQ(split->grains.size(), 2u);
  const double total = split->grains[0].area_px + split->grains[1].area_px;
  EXPECT_NEAR(total, merged->grains[0].area_px, 0.5);  // no pixel lost
  for (const auto& s : split->grains) {
    EXPECT_NEAR(s.area_px / total, 0.5, 0.02);
    // Each part is a disc cut by the neck: the cut is at x = 68, 18 px from either centre.
    EXPECT_NEAR(s.length_major_px, 40.0, 1.5);
    EXPECT_NEAR(s.length_minor_px, 38.0, 1.5);
  }
  EXPECT_LT(std::min(split->grains[0].centroid_x, split->grains[1].centroid_x), 68);
  EXPECT_GT(std::max(split->grains[0].centroid_x, split->grains[1].centroid_x), 68);
  // A single ellipse (one distance maximum ridge) is never split, even with separation on.
  auto one = analyse_image(render(140, 100, {{true, 70, 50, 90, 30, 0.2}}), o);
  ASSERT_TRUE(one);
  EXPECT_EQ(one->grains.size(), 1u);
  // With a depth larger than the neck depth the discs stay one grain.
  o.separation_depth_px = 15;
  auto deep = analyse_image(img, o);
  ASSERT_TRUE(deep);
  EXPECT_EQ(deep->grains.size(), 1u);
}
