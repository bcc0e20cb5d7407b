// Averages in a measurement sphere (dem::measure_in_sphere) against the exact stress of a
// pressed rectangular lattice.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dem/region_measures.hpp"
#include "dem/world.hpp"

using namespace grainlab;
using namespace grainlab::dem;

namespace {
// n³ equal spheres on a rectangular lattice pressed by the six walls: overlap δ_a between
// neighbours along axis a and the same δ_a at the two walls of that axis, so that every force
// cancels (an exact static equilibrium). The contact force along a is F_a = k_n·δ_a and the
// lattice carries σ_aa = F_a / (pitch_b·pitch_c), pitch_a = 2r − δ_a.
struct Lattice {
  World world;
  Vec3 pitch, force;
};
Lattice pressed_lattice(int n, double r, const Vec3& delta, double kn) {
  WorldDef def;
  def.particle_law = LinearSpringCoulomb{.k_n = kn, .k_s = kn / 3, .mu = 0.453};
  def.wall_law = LinearSpringCoulomb{.k_n = kn, .k_s = kn / 3, .mu = 0.0};
  Vec3 pitch;
  WallBox box;
  box.lo = {0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    pitch[a] = 2 * r - delta[a];
    box.hi[a] = 2 * (r - delta[a]) + (n - 1) * pitch[a];
  }
  std::vector<SphereInit> s;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        s.push_back({{r - delta.x + i * pitch.x, r - delta.y + j * pitch.y, r - delta.z + k * pitch.z}, r, 2500.0});
  auto w = World::create(def, s, box);
  EXPECT_TRUE(w) << (w ? "" : w.error().message);
  EXPECT_TRUE(w->step());  // one force evaluation
  return {std::move(w).value(), pitch, {kn * delta.x, kn * delta.y, kn * delta.z}};
}
}  // namespace

TEST(MeasurementSphere, StressOfAPressedLatticeIsItsExactStress) {
  const int n = 9;
  const double r = 0.45e-3, kn = 3e7;
  // Unequal overlaps: a deviatoric state, σ_zz about twice σ_xx.
  Lattice l = pressed_lattice(n, r, {1e-7, 1.3e-7, 2e-7}, kn);
  const SphereRegion region = central_sphere_region(l.world);
  const WallBox& b = l.world.walls();
  // Centred, one sphere diameter clear of the nearest wall.
  EXPECT_NEAR(region.radius, 0.5 * std::min({b.length(0), b.length(1), b.length(2)}) - 2 * r, 1e-15);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(region.centre[a], 0.5 * b.length(a), 1e-15);

  const RegionMeasures m = measure_in_sphere(l.world, region);
  std::size_t inside = 0;  // brute-force count of the centres in the region
  for (const Vec3& x : l.world.particles().x) inside += norm(x - region.centre) < region.radius;
  EXPECT_EQ(m.spheres, inside);
  EXPECT_GT(m.spheres, 100u);

  Vec3 exact;
  for (int a = 0; a < 3; ++a) exact[a] = l.force[a] / (l.pitch[(a + 1) % 3] * l.pitch[(a + 2) % 3]);
  // Every sphere in the region has its six lattice contacts, so each component is the exact one
  // times φ_region / φ_lattice: the ratios of the components are exact, and so is q/p'.
  const double s3 = 0.5 * (m.stress(0, 0) + m.stress(1, 1)), s3x = 0.5 * (exact.x + exact.y);
  const double q = m.stress(2, 2) - s3, p = m.stress.trace() / 3;
  const double qx = exact.z - s3x, px = (exact.x + exact.y + exact.z) / 3;
  EXPECT_NEAR(q / p, qx / px, 1e-9 * qx / px);
  EXPECT_NEAR(m.stress(0, 0) / m.stress(2, 2), exact.x / exact.z, 1e-9);
  // The magnitude: φ_region of a lattice cut by a sphere of ~5 pitches differs from the lattice's
  // π/6·(2r)³/(pitch³) by the cut's granularity, measured 1–2 %.
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(m.stress(a, a) / exact[a], 1.0, 0.03) << "axis " << a;
  // No shear stress in the lattice.
  EXPECT_NEAR(m.stress(0, 2), 0.0, 1e-9 * exact.z);
  EXPECT_NEAR(m.stress(1, 2), 0.0, 1e-9 * exact.z);
  // The wall stress of the same box agrees with the lattice's to the wall layers' share.
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(b.normal_stress(a) / exact[a], 1.0, 0.01) << "axis " << a;
  // The region's porosity is the lattice's within the same few %.
  const double phi_lattice = 4.0 / 3.0 * std::numbers::pi * r * r * r / (l.pitch.x * l.pitch.y * l.pitch.z);
  EXPECT_NEAR(m.solid_fraction / phi_lattice, 1.0, 0.03);
}

TEST(MeasurementSphere, NoRoomForOneGivesAnEmptyRegion) {
  // 2³ spheres: half the side minus a diameter is negative.
  Lattice l = pressed_lattice(2, 0.45e-3, {1e-7, 1e-7, 1e-7}, 3e7);
  const SphereRegion region = central_sphere_region(l.world);
  EXPECT_EQ(region.radius, 0.0);
  const RegionMeasures m = measure_in_sphere(l.world, region);
  EXPECT_EQ(m.spheres, 0u);
  EXPECT_EQ(m.stress.trace(), 0.0);
}
