// Convex hull, minimum-area rectangle (against a brute-force oracle and exact polygons),
// outline tracing.
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "shape/geometry.hpp"

using namespace grainlab::shape;

TEST(ShapeGeometry, HullOfSquareWithInteriorAndCollinearPoints) {
  std::vector<Point> pts{{0, 0}, {2, 0}, {4, 0}, {4, 4}, {0, 4}, {2, 2}, {1, 3}, {0, 2}};
  auto h = convex_hull(pts);
  ASSERT_EQ(h.size(), 4u);
  EXPECT_DOUBLE_EQ(polygon_area(h), 16.0);  // counter-clockwise (y up): positive
}

TEST(ShapeGeometry, RectangleOfRotatedRectangleIsExact) {
  // Corners of a 10 x 4 rectangle rotated by 30 degrees: the result must be the rectangle itself.
  const double a = 30.0 * std::numbers::pi / 180.0, c = std::cos(a), s = std::sin(a);
  std::vector<Point> pts;
  for (auto [u, v] : {std::pair{-5.0, -2.0}, {5.0, -2.0}, {5.0, 2.0}, {-5.0, 2.0}})
    pts.push_back({3 + u * c - v * s, 7 + u * s + v * c});
  auto r = min_area_rectangle(convex_hull(pts));
  EXPECT_NEAR(r.length_major, 10.0, 1e-12);
  EXPECT_NEAR(r.length_minor, 4.0, 1e-12);
  EXPECT_NEAR(r.angle_major, a, 1e-12);
  EXPECT_NEAR(r.centre.x, 3.0, 1e-12);
  EXPECT_NEAR(r.centre.y, 7.0, 1e-12);
}

TEST(ShapeGeometry, RotatingCalipersMatchBruteForce) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int t = 0; t < 3000; ++t) {
    std::vector<Point> pts;
    const int n = 3 + static_cast<int>(rng() % 60);
    const double sx = 1 + 10 * (U(rng) + 1);
    for (int i = 0; i < n; ++i) pts.push_back({std::round(sx * U(rng) * 10), std::round(10 * U(rng))});
    auto h = convex_hull(pts);
    if (h.size() < 3) continue;
    const auto fast = min_area_rectangle(h), slow = min_area_rectangle_brute_force(h);
    ASSERT_NEAR(fast.area(), slow.area(), 1e-9 * slow.area()) << "trial " << t;
    // Every hull point lies in the rectangle (up to rounding).
    const double ux = std::cos(fast.angle_major), uy = std::sin(fast.angle_major);
    for (const auto& p : h) {
      const double u = (p.x - fast.centre.x) * ux + (p.y - fast.centre.y) * uy;
      const double v = -(p.x - fast.centre.x) * uy + (p.y - fast.centre.y) * ux;
      ASSERT_LE(std::abs(u), 0.5 * fast.length_major + 1e-9);
      ASSERT_LE(std::abs(v), 0.5 * fast.length_minor + 1e-9);
    }
  }
}

TEST(ShapeGeometry, RectangleOfFinePolygonEllipseHasAxesAsSides) {
  // The minimum-area rectangle of an ellipse is 2a x 2b along its axes (area 4ab, against
  // 2(a^2+b^2) at 45 degrees).
  const double a = 30, b = 12, th = 0.7;
  std::vector<Point> pts;
  for (int k = 0; k < 4000; ++k) {
    const double t = 2 * std::numbers::pi * k / 4000;
    const double u = a * std::cos(t), v = b * std::sin(t);
    pts.push_back({u * std::cos(th) - v * std::sin(th), u * std::sin(th) + v * std::cos(th)});
  }
  auto r = min_area_rectangle(convex_hull(pts));
  EXPECT_NEAR(r.length_major, 2 * a, 1e-3);
  EXPECT_NEAR(r.length_minor, 2 * b, 1e-3);
  EXPECT_NEAR(r.angle_major, th, 1e-3);
}

TEST(ShapeGeometry, PixelOutlineOfAxisAlignedBlockIsThePixelSquares) {
  // Pixels (0..9) x (0..4): centres hull is 9 x 4; the estimate moves each side out by 0.5 px.
  std::vector<Point> pts{{0, 0}, {9, 0}, {9, 4}, {0, 4}};
  auto est = pixel_outline_estimate(convex_hull(pts));
  auto r = min_area_rectangle(est);
  EXPECT_NEAR(r.length_major, 10.0, 1e-9);
  EXPECT_NEAR(r.length_minor, 5.0, 1e-9);
  EXPECT_NEAR(polygon_area(est), 50.0, 1e-9);
  // A single pixel: its unit square.
  auto one = pixel_outline_estimate(convex_hull({{3, 3}}));
  EXPECT_NEAR(polygon_area(one), 1.0, 1e-12);
}

TEST(ShapeGeometry, TraceOutlineOfBlockAndOfDiagonalChain) {
  LabelImage L;
  L.width = 8;
  L.height = 6;
  L.v.assign(48, 0);
  L.count = 1;
  for (int y = 1; y <= 4; ++y)
    for (int x = 2; x <= 5; ++x) L.v[y * 8 + x] = 1;  // 4 x 4 block
  auto o = trace_outline(L, 1, {2, 1});
  EXPECT_EQ(o.size(), 12u);  // the 12 border pixels of a 4 x 4 block, each once
  for (std::size_t i = 0; i < o.size(); ++i) {
    const auto& p = o[i];
    const auto& q = o[(i + 1) % o.size()];
    EXPECT_LE(std::max(std::abs(p.x - q.x), std::abs(p.y - q.y)), 1);
    EXPECT_TRUE(p.x == 2 || p.x == 5 || p.y == 1 || p.y == 4);
  }
  // A diagonal chain of three pixels (8-connected): the tracer walks there and back.
  std::fill(L.v.begin(), L.v.end(), 0);
  L.v[0 * 8 + 1] = L.v[1 * 8 + 2] = L.v[2 * 8 + 3] = 1;
  auto d = trace_outline(L, 1, {1, 0});
  EXPECT_EQ(d.size(), 4u);  // (1,0) (2,1) (3,2) (2,1)
  auto single = trace_outline(L, 7, {0, 0});
  EXPECT_EQ(single.size(), 1u);
}
