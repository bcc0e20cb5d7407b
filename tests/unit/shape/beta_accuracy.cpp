// shape_beta_accuracy: the accuracy table of docs/shape.md. Rectangles and ellipses of known
// beta and L_m are digitised (a pixel is grain when its centre is inside: a binary image) at
// random angles and sub-pixel offsets, 400 placements per case; beta is measured the way
// `grainlab shape` does it (hull of the pixel centres -> pixel outline estimate -> minimum-area
// rectangle) and, for comparison, on the hull of the pixel centres and of the pixel corners.
//   shape_beta_accuracy [PLACEMENTS]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "shape/geometry.hpp"

using namespace grainlab::shape;

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 400;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  std::printf("shape    L_m  beta | estimate: mean   p95    max   >2%% | pixel centres: mean  max | pixel corners: mean  max\n");
  for (int ellipse = 0; ellipse < 2; ++ellipse)
    for (double minor : {30.0, 60.0})
      for (double beta : {1.0, 1.2, 1.5, 2.0, 3.0}) {
        std::vector<double> err[3];
        for (int t = 0; t < n; ++t) {
          const double th = U(rng) * 3.141592653589793, c = std::cos(th), s = std::sin(th);
          const double a = 0.5 * beta * minor, b = 0.5 * minor, ox = U(rng), oy = U(rng);
          const int r = static_cast<int>(a + 3);
          std::vector<Point> centres, corners;
          for (int y = -r; y <= r; ++y) {
            int x0 = 1 << 30, x1 = -(1 << 30);
            for (int x = -r; x <= r; ++x) {
              const double X = x + ox, Y = y + oy, u = X * c + Y * s, v = -X * s + Y * c;
              const bool in = ellipse ? u * u / (a * a) + v * v / (b * b) <= 1 : std::abs(u) <= a && std::abs(v) <= b;
              if (in) x0 = std::min(x0, x), x1 = std::max(x1, x);
            }
            if (x0 > x1) continue;
            for (int x : {x0, x1}) {
              centres.push_back({double(x), double(y)});
              for (double dx : {-0.5, 0.5})
                for (double dy : {-0.5, 0.5}) corners.push_back({x + dx, y + dy});
            }
          }
          const auto hull = convex_hull(centres);
          const Rectangle rs[3] = {min_area_rectangle(pixel_outline_estimate(hull)), min_area_rectangle(hull),
                                   min_area_rectangle(convex_hull(corners))};
          for (int m = 0; m < 3; ++m) err[m].push_back(rs[m].length_major / rs[m].length_minor / beta - 1);
        }
        double stats[3][2];
        for (int m = 0; m < 3; ++m) {
          double mean = 0, mx = 0;
          for (double e : err[m]) mean += e, mx = std::max(mx, std::abs(e));
          stats[m][0] = mean / n;
          stats[m][1] = mx;
        }
        std::vector<double> a0;
        for (double e : err[0]) a0.push_back(std::abs(e));
        std::sort(a0.begin(), a0.end());
        const long over = std::count_if(a0.begin(), a0.end(), [](double e) { return e > 0.02; });
        std::printf("%-9s %3.0f  %4.2f | %+7.2f%% %5.2f%% %5.2f%% %4.1f%% | %+7.2f%% %5.2f%% | %+7.2f%% %5.2f%%\n",
                    ellipse ? "ellipse" : "rectangle", minor, beta, 100 * stats[0][0], 100 * a0[size_t(0.95 * (n - 1))],
                    100 * stats[0][1], 100.0 * over / n, 100 * stats[1][0], 100 * stats[1][1], 100 * stats[2][0],
                    100 * stats[2][1]);
      }
}
