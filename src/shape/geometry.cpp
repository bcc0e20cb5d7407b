#include "shape/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace grainlab::shape {

namespace {
double cross(const Point& o, const Point& a, const Point& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}
}  // namespace

std::vector<Point> convex_hull(std::vector<Point> pts) {
  std::sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) {
    return a.x != b.x ? a.x < b.x : a.y < b.y;
  });
  // Points closer than a tolerance count as one, and nearly collinear ones are dropped, so that
  // the hull is strictly convex (the rotating calipers rely on it).
  double scale = 0;
  for (const auto& p : pts) scale = std::max({scale, std::abs(p.x), std::abs(p.y)});
  const double tol = 1e-9 * std::max(scale, 1.0);
  pts.erase(std::unique(pts.begin(), pts.end(),
                        [&](const Point& a, const Point& b) {
                          return std::abs(a.x - b.x) <= tol && std::abs(a.y - b.y) <= tol;
                        }),
            pts.end());
  if (pts.size() < 3) return pts;
  const double ctol = tol * std::max(scale, 1.0);
  std::vector<Point> h(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p) <= ctol) --k;
    h[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= ctol) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

double polygon_area(const std::vector<Point>& poly) {
  double a = 0;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = poly[i];
    const auto& q = poly[(i + 1) % n];
    a += p.x * q.y - q.x * p.y;
  }
  return 0.5 * a;
}

namespace {

struct Candidate {
  double area = 0, along = 0, across = 0;
  double ux = 1, uy = 0;        // edge direction
  double umin = 0, umax = 0;    // projections on u relative to the edge start
  double nmax = 0;              // inward extent
  Point origin;
};

Rectangle to_rectangle(const Candidate& c) {
  Rectangle r;
  const double nx = -c.uy, ny = c.ux;  // inward normal of a counter-clockwise hull edge
  const Point o = c.origin;
  r.corners[0] = {o.x + c.ux * c.umin, o.y + c.uy * c.umin};
  r.corners[1] = {o.x + c.ux * c.umax, o.y + c.uy * c.umax};
  r.corners[2] = {r.corners[1].x + nx * c.nmax, r.corners[1].y + ny * c.nmax};
  r.corners[3] = {r.corners[0].x + nx * c.nmax, r.corners[0].y + ny * c.nmax};
  r.centre = {0.5 * (r.corners[0].x + r.corners[2].x), 0.5 * (r.corners[0].y + r.corners[2].y)};
  double ang;
  if (c.along >= c.across) {
    r.length_major = c.along;
    r.length_minor = c.across;
    ang = std::atan2(c.uy, c.ux);
  } else {
    r.length_major = c.across;
    r.length_minor = c.along;
    ang = std::atan2(ny, nx);
  }
  ang = std::fmod(ang, std::numbers::pi);
  if (ang < 0) ang += std::numbers::pi;
  if (ang >= std::numbers::pi) ang -= std::numbers::pi;
  r.angle_major = ang;
  return r;
}

Rectangle degenerate(const std::vector<Point>& hull) {
  Rectangle r;
  if (hull.empty()) return r;
  r.centre = hull[0];
  r.corners = {hull[0], hull[0], hull[0], hull[0]};
  if (hull.size() == 2) {
    const double dx = hull[1].x - hull[0].x, dy = hull[1].y - hull[0].y;
    r.length_major = std::hypot(dx, dy);
    double ang = std::atan2(dy, dx);
    if (ang < 0) ang += std::numbers::pi;
    if (ang >= std::numbers::pi) ang -= std::numbers::pi;
    r.angle_major = ang;
    r.centre = {0.5 * (hull[0].x + hull[1].x), 0.5 * (hull[0].y + hull[1].y)};
    r.corners = {hull[0], hull[1], hull[1], hull[0]};
  }
  return r;
}

}  // namespace

Rectangle min_area_rectangle(const std::vector<Point>& hull) {
  const std::size_t n = hull.size();
  if (n < 3) return degenerate(hull);
  auto edge = [&](std::size_t i, double& ux, double& uy) {
    const auto& a = hull[i];
    const auto& b = hull[(i + 1) % n];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    ux = (b.x - a.x) / len;
    uy = (b.y - a.y) / len;
  };
  Candidate best;
  best.area = -1;
  std::size_t right = 0, top = 0, left = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double ux, uy;
    edge(i, ux, uy);
    const Point o = hull[i];
    auto pu = [&](std::size_t j) { return (hull[j % n].x - o.x) * ux + (hull[j % n].y - o.y) * uy; };
    auto pn = [&](std::size_t j) { return -(hull[j % n].x - o.x) * uy + (hull[j % n].y - o.y) * ux; };
    if (i == 0) {  // full scan once; afterwards the three calipers only move forward
      for (std::size_t j = 0; j < n; ++j) {
        if (pu(j) > pu(right)) right = j;
        if (pn(j) > pn(top)) top = j;
        if (pu(j) < pu(left)) left = j;
      }
    } else {
      for (std::size_t s = 0; s < n && pu(right + 1) > pu(right); ++s) right = (right + 1) % n;
      for (std::size_t s = 0; s < n && pn(top + 1) > pn(top); ++s) top = (top + 1) % n;
      for (std::size_t s = 0; s < n && pu(left + 1) < pu(left); ++s) left = (left + 1) % n;
    }
    Candidate c;
    c.ux = ux;
    c.uy = uy;
    c.origin = o;
    c.umax = pu(right);
    c.umin = std::min(0.0, pu(left));
    c.nmax = pn(top);
    c.along = c.umax - c.umin;
    c.across = c.nmax;
    c.area = c.along * c.across;
    if (best.area < 0 || c.area < best.area) best = c;
  }
  return to_rectangle(best);
}

Rectangle min_area_rectangle_brute_force(const std::vector<Point>& hull) {
  const std::size_t n = hull.size();
  if (n < 3) return degenerate(hull);
  Candidate best;
  best.area = -1;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = hull[i];
    const auto& b = hull[(i + 1) % n];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    Candidate c;
    c.ux = (b.x - a.x) / len;
    c.uy = (b.y - a.y) / len;
    c.origin = a;
    c.umin = 0;
    c.umax = 0;
    c.nmax = 0;
    for (const auto& p : hull) {
      const double u = (p.x - a.x) * c.ux + (p.y - a.y) * c.uy;
      const double v = -(p.x - a.x) * c.uy + (p.y - a.y) * c.ux;
      c.umin = std::min(c.umin, u);
      c.umax = std::max(c.umax, u);
      c.nmax = std::max(c.nmax, v);
    }
    c.along = c.umax - c.umin;
    c.across = c.nmax;
    c.area = c.along * c.across;
    if (best.area < 0 || c.area < best.area) best = c;
  }
  return to_rectangle(best);
}

namespace {
std::vector<Point> clip_half_plane(const std::vector<Point>& poly, double nx, double ny, double c) {
  std::vector<Point> out;
  out.reserve(poly.size() + 1);
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Point& p = poly[i];
    const Point& q = poly[(i + 1) % n];
    const double fp = nx * p.x + ny * p.y - c, fq = nx * q.x + ny * q.y - c;
    if (fp <= 0) out.push_back(p);
    if ((fp < 0 && fq > 0) || (fp > 0 && fq < 0)) {
      const double t = fp / (fp - fq);
      out.push_back({p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)});
    }
  }
  return out;
}
}  // namespace

std::vector<Point> pixel_outline_estimate(const std::vector<Point>& hull) {
  const std::size_t n = hull.size();
  if (n < 3) {
    std::vector<Point> corners;
    for (const auto& p : hull)
      for (double dx : {-0.5, 0.5})
        for (double dy : {-0.5, 0.5}) corners.push_back({p.x + dx, p.y + dy});
    return convex_hull(std::move(corners));
  }
  double minx = hull[0].x, maxx = minx, miny = hull[0].y, maxy = miny;
  for (const auto& p : hull) {
    minx = std::min(minx, p.x);
    maxx = std::max(maxx, p.x);
    miny = std::min(miny, p.y);
    maxy = std::max(maxy, p.y);
  }
  std::vector<Point> poly{{minx - 1, miny - 1}, {maxx + 1, miny - 1}, {maxx + 1, maxy + 1}, {minx - 1, maxy + 1}};
  for (std::size_t i = 0; i < n; ++i) {
    const Point& a = hull[i];
    const Point& b = hull[(i + 1) % n];
    const long dx = std::lround(b.x - a.x), dy = std::lround(b.y - a.y);
    const long g = std::gcd(std::labs(dx), std::labs(dy));
    const double len = std::hypot(double(dx), double(dy));
    const double spacing = double(g) / len;  // 1 / |primitive direction|
    const double nx = double(dy) / len, ny = -double(dx) / len;  // outward for a counter-clockwise hull
    poly = clip_half_plane(poly, nx, ny, nx * a.x + ny * a.y + 0.5 * spacing);
  }
  return convex_hull(std::move(poly));
}

std::vector<Pixel> trace_outline(const LabelImage& labels, std::int32_t label, Pixel start) {
  // Clockwise on screen (y down), starting west.
  static constexpr int DX[8] = {-1, -1, 0, 1, 1, 1, 0, -1};
  static constexpr int DY[8] = {0, -1, -1, -1, 0, 1, 1, 1};
  auto inside = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < labels.width && y < labels.height && labels.at(x, y) == label;
  };
  auto dir_of = [](int dx, int dy) {
    for (int k = 0; k < 8; ++k)
      if (DX[k] == dx && DY[k] == dy) return k;
    return 0;
  };
  std::vector<Pixel> out{start};
  // From pixel c with background neighbour in direction b, the next boundary pixel clockwise.
  auto step = [&](Pixel c, int b, Pixel& next, int& next_b) {
    for (int k = 1; k <= 8; ++k) {
      const int d = (b + k) % 8;
      const int nx = c.x + DX[d], ny = c.y + DY[d];
      if (inside(nx, ny)) {
        const int pd = (b + k - 1) % 8;  // the background pixel checked just before
        const int bx = c.x + DX[pd], by = c.y + DY[pd];
        next = {nx, ny};
        next_b = dir_of(bx - nx, by - ny);
        return true;
      }
    }
    return false;
  };
  Pixel c = start, n;
  int b = 0, nb = 0;  // west of the first raster pixel is background
  if (!step(c, b, n, nb)) return out;
  const Pixel second = n;
  const std::size_t guard = 4 * static_cast<std::size_t>(labels.width + 2) * (labels.height + 2);
  for (std::size_t it = 0; it < guard; ++it) {
    c = n;
    b = nb;
    if (!step(c, b, n, nb)) break;
    if (c.x == start.x && c.y == start.y && n.x == second.x && n.y == second.y) break;
    out.push_back(c);
  }
  return out;
}

}  // namespace grainlab::shape
