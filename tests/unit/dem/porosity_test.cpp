// Porosity in a measurement sphere: the lens volume against a brute-force grid count, and the
// region porosity of a random cloud against a point count.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem/world.hpp"
#include "support/scenes.hpp"

using namespace grainlab;
using namespace grainlab::dem;

namespace {
// Volume of {|x| < R} ∩ {|x − (d,0,0)| < r} by counting the centres of an n³ grid of cells.
double grid_intersection(double R, double r, double d, int n) {
  const double lo = -R, hi = R, h = (hi - lo) / n;
  long inside = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const double x = lo + (i + 0.5) * h, y = lo + (j + 0.5) * h, z = lo + (k + 0.5) * h;
        if (x * x + y * y + z * z < R * R && (x - d) * (x - d) + y * y + z * z < r * r) ++inside;
      }
  return inside * h * h * h;
}
}  // namespace

TEST(Porosity, LensVolumeMatchesAGridCount) {
  const double pi = std::numbers::pi;
  EXPECT_DOUBLE_EQ(sphere_intersection_volume(1.0, 0.3, 2.0), 0.0);            // apart
  EXPECT_DOUBLE_EQ(sphere_intersection_volume(1.0, 0.3, 0.5), 4.0 / 3.0 * pi * 0.027);  // inside
  EXPECT_DOUBLE_EQ(sphere_intersection_volume(0.3, 1.0, 0.5), 4.0 / 3.0 * pi * 0.027);  // contains
  for (double d : {0.75, 0.9, 1.0, 1.2}) {
    const double exact = sphere_intersection_volume(1.0, 0.3, d);
    const double grid = grid_intersection(1.0, 0.3, d, 240);
    // Grid error ~ surface × cell: well below 1 % of the small sphere's volume at 240³.
    EXPECT_NEAR(exact, grid, 0.01 * 4.0 / 3.0 * pi * 0.027) << "d = " << d;
  }
  // Continuity at the two limits of the lens branch.
  EXPECT_NEAR(sphere_intersection_volume(1.0, 0.3, 0.7 + 1e-12), 4.0 / 3.0 * pi * 0.027, 1e-9);
  EXPECT_NEAR(sphere_intersection_volume(1.0, 0.3, 1.3 - 1e-12), 0.0, 1e-9);
}

TEST(Porosity, MeasurementSphereOfACloudMatchesAPointCount) {
  auto box = test::cube_box(5e-3);
  auto s = test::random_cloud(300, 0.25e-3, 0.4e-3, box, 3, 2500.0, 0.3);
  WorldDef def;
  auto w = World::create(def, s, box);
  ASSERT_TRUE(w) << w.error().message;
  const Vec3 c{2.5e-3, 2.5e-3, 2.5e-3};
  const double R = 2.0e-3;
  const auto por = porosity_in_sphere(*w, c, R);
  // Oracle: the fraction of a regular grid of points in the region covered by some sphere.
  const int n = 90;
  long in_region = 0, covered = 0;
  const auto& p = w->particles();
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Vec3 x{c.x - R + (i + 0.5) * 2 * R / n, c.y - R + (j + 0.5) * 2 * R / n, c.z - R + (k + 0.5) * 2 * R / n};
        if (norm(x - c) >= R) continue;
        ++in_region;
        for (std::size_t q = 0; q < p.size(); ++q)
          if (norm(x - p.x[q]) < p.r[q]) {
            ++covered;
            break;
          }
      }
  const double phi_count = static_cast<double>(covered) / in_region;
  EXPECT_NEAR(por.solid_fraction, phi_count, 0.01);
  EXPECT_NEAR(por.void_ratio, (1 - por.solid_fraction) / por.solid_fraction, 1e-12);
  EXPECT_GT(por.solid_fraction, 0.2);  // a cloud at solid fraction 0.3: the region is not empty
}
