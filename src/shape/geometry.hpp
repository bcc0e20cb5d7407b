#pragma once
// Plane geometry of grain outlines: convex hull, minimum-area enclosing rectangle (rotating
// calipers), polygon area, and boundary tracing on a label image.
#include <array>
#include <cstdint>
#include <vector>

#include "shape/segment.hpp"

namespace grainlab::shape {

struct Point {
  double x = 0, y = 0;
};

/// Convex hull (Andrew's monotone chain), counter-clockwise in a y-up frame (clockwise as seen
/// in an image, whose y points down), without collinear points and without repeating the first
/// point. Fewer than three distinct points give the distinct points.
std::vector<Point> convex_hull(std::vector<Point> points);

/// Signed area of a polygon (shoelace formula); positive for counter-clockwise in a y-up frame.
double polygon_area(const std::vector<Point>& polygon);

struct Rectangle {
  double length_major = 0;    ///< L_M, the longer side
  double length_minor = 0;    ///< L_m, the shorter side
  double angle_major = 0;     ///< direction of the long side, radians in [0, pi), in the frame of
                              ///< the input points (measured from +x towards +y)
  Point centre;
  std::array<Point, 4> corners{};  ///< in order around the rectangle
  double area() const { return length_major * length_minor; }
};

/// Minimum-area rectangle enclosing a convex polygon (as returned by convex_hull), by rotating
/// calipers: the optimum has one side on a hull edge (Freeman & Shapira 1975), and the calipers
/// visit every edge direction in O(n). Degenerate hulls (a point or a segment) give zero sides.
Rectangle min_area_rectangle(const std::vector<Point>& hull);

/// Reference implementation for tests: every hull edge direction tried with a full O(n) scan.
Rectangle min_area_rectangle_brute_force(const std::vector<Point>& hull);

/// The convex outline of a digitised convex shape, estimated from the convex hull of the centres
/// of its pixels (integer coordinates, as returned by convex_hull). The true boundary lies
/// between each hull edge and the next lattice line parallel to it, which is 1/|p| away for the
/// edge's primitive lattice direction p (1 px for an axis-parallel edge, 0.71 px at 45 degrees,
/// much less for a long edge in a generic direction); each edge is moved outwards by half that
/// spacing and the polygon is the intersection of the moved half-planes. A hull of fewer than
/// three points (a single pixel or a straight line of pixels) gives the hull of the pixel
/// squares instead.
std::vector<Point> pixel_outline_estimate(const std::vector<Point>& centre_hull);

struct Pixel {
  std::int32_t x = 0, y = 0;
};

/// Outer boundary of the 8-connected region with label `label` that contains `start`, which must
/// be the region's first pixel in raster order. Moore-neighbour tracing with Jacob's stopping
/// criterion: the boundary pixels in order (clockwise as seen in the image), each 8-adjacent to
/// the next; a one-pixel region gives that pixel.
std::vector<Pixel> trace_outline(const LabelImage& labels, std::int32_t label, Pixel start);

}  // namespace grainlab::shape
