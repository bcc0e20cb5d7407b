// The periodic cell (dem/periodic_cell.hpp): the neighbour search across the faces against a
// brute-force oracle, the stress of affinely deformed lattices against their analytic values,
// and Thornton's face-centred cubic array against its peak stress ratio 2(1+μ)/(1−μ).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/rng.hpp"
#include "control/cell_servo.hpp"
#include "dem/neighbor/pair_search.hpp"
#include "dem/world.hpp"

using namespace grainlab;
using namespace grainlab::dem;
using namespace grainlab::control;  // the cell servo drives the cells these tests load

namespace {

// Random centres anywhere in the cell h (reduced coordinates uniform in [0, 1)); overlaps allowed.
std::vector<Vec3> random_in_cell(const Mat3& h, std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Vec3> x(n);
  for (Vec3& p : x) p = h * Vec3{rng.uniform(), rng.uniform(), rng.uniform()};
  return x;
}

void expect_same_pairs(const std::vector<Vec3>& x, const std::vector<double>& r, double skin, const Mat3& h) {
  std::vector<PairKey> k1, k2;
  std::vector<PairImage> i1, i2;
  find_pairs_periodic(x, r, skin, h, 2, k1, i1);
  find_pairs_periodic_brute_force(x, r, skin, h, k2, i2);
  ASSERT_EQ(k1.size(), k2.size());
  ASSERT_EQ(i1.size(), k1.size());
  std::size_t across = 0;
  for (std::size_t q = 0; q < k1.size(); ++q) {
    ASSERT_EQ(k1[q], k2[q]) << "pair " << q;
    for (int a = 0; a < 3; ++a) ASSERT_EQ(i1[q].n[a], i2[q].n[a]) << "pair " << q;
    across += !i1[q].is_zero();
  }
  EXPECT_GT(across, k1.size() / 10) << "the scene should have many pairs across the faces";
}

// A simple cubic lattice of m³ spheres of radius R, spacings a (per axis), in its periodic cell.
struct Lattice {
  std::vector<SphereInit> spheres;
  PeriodicCell cell;
};
Lattice simple_cubic(int m, double R, const Vec3& a) {
  Lattice l;
  l.cell = PeriodicCell::box({m * a.x, m * a.y, m * a.z});
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < m; ++k)
        l.spheres.push_back({{(i + 0.5) * a.x, (j + 0.5) * a.y, (k + 0.5) * a.z}, R, 2500.0});
  return l;
}

// Face-centred cubic: m³ unit cubes of side c, 4 spheres each.
Lattice face_centred_cubic(int m, double R, double c) {
  Lattice l;
  l.cell = PeriodicCell::box({m * c, m * c, m * c});
  const Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < m; ++k)
        for (const Vec3& b : basis)
          l.spheres.push_back({{(i + b.x + 0.25) * c, (j + b.y + 0.25) * c, (k + b.z + 0.25) * c}, R, 2500.0});
  return l;
}

}  // namespace

TEST(PeriodicSearch, MatchesBruteForceInAnOrthorhombicCell) {
  const Mat3 h = PeriodicCell::box({4e-3, 5e-3, 6e-3}).h;
  const auto x = random_in_cell(h, 400, 7);
  Rng rng(8);
  std::vector<double> r(x.size());
  for (double& v : r) v = rng.uniform(0.15e-3, 0.45e-3);
  expect_same_pairs(x, r, 0.05e-3, h);
}

TEST(PeriodicSearch, MatchesBruteForceInATriclinicCell) {
  // Sheared (x tilted by 0.3 of z, y by −0.2 of x): images are no longer axis-aligned shifts.
  Mat3 h = PeriodicCell::box({5e-3, 5e-3, 5e-3}).h;
  h(0, 2) = 0.3 * 5e-3;
  h(1, 0) = -0.2 * 5e-3;
  const auto x = random_in_cell(h, 400, 11);
  Rng rng(12);
  std::vector<double> r(x.size());
  for (double& v : r) v = rng.uniform(0.1e-3, 0.4e-3);
  expect_same_pairs(x, r, 0.05e-3, h);
}

TEST(PeriodicCell, RefusesACellTooSmallForOneImagePerPair) {
  const Lattice l = simple_cubic(2, 1e-3, {1.9e-3, 1.9e-3, 1.9e-3});  // width 3.8 mm < 2(2R + skin)
  WorldDef def;
  auto w = World::create(def, l.spheres, l.cell);
  ASSERT_FALSE(w);
  EXPECT_NE(w.error().message.find("smallest width"), std::string::npos) << w.error().message;
}

TEST(PeriodicCell, AffineCompressionOfASimpleCubicLatticeGivesTheAnalyticStress) {
  // Spacings a_x, a_y, a_z < 2R: every contact is a normal spring, and by symmetry every sphere
  // stays in equilibrium under an affine deformation. Contact stress per axis:
  //   σ_xx = k_n·(2R − a_x)/(a_y·a_z)  (one contact per sphere and axis, volume a_x·a_y·a_z each).
  // The cell is compressed from the touching lattice by a constant L over 400 steps.
  const double R = 1e-3, kn = 3e7;
  Lattice l = simple_cubic(4, R, {2 * R, 2 * R, 2 * R});
  WorldDef def;
  def.particle_law = LinearSpringCoulomb{.k_n = kn, .k_s = 1e7, .mu = 0.5};
  auto w = World::create(def, l.spheres, l.cell);
  ASSERT_TRUE(w) << w.error().message;
  const int steps = 400;
  const Vec3 strain{1e-3, 2e-3, 0.5e-3};  // compressive
  for (int a = 0; a < 3; ++a) w->cell().velocity_gradient(a, a) = -strain[a] / (steps * w->time_step());
  ASSERT_TRUE(w->step(steps));
  // The engine's cell stress is from the forces at the last step's start (cell before its last
  // advance): compare it with the analytic value at that cell. measure() pairs those forces with
  // the current branch vectors and volume: σ_aa = F(a_prev)/(b_now·c_now). The fluctuation
  // stays at round-off against the affine velocities (L·width).
  Mat3 h_prev = w->cell().h;
  for (int a = 0; a < 3; ++a) h_prev(a, a) /= 1 + w->cell().velocity_gradient(a, a) * w->time_step();
  const Mat3 h_now = w->cell().h;
  const Measures m = w->measure();
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    const double ap = h_prev(a, a) / 4, bp = h_prev(b, b) / 4, cp = h_prev(c, c) / 4;
    const double an = h_now(a, a) / 4, bn = h_now(b, b) / 4, cn = h_now(c, c) / 4;
    const double engine = kn * (2 * R - ap) / (bp * cp);
    const double now = kn * (2 * R - ap) / (bn * cn);
    (void)an;
    EXPECT_NEAR(w->cell().contact_stress(a, a), engine, 1e-9 * engine) << "axis " << a;
    EXPECT_NEAR(m.love_weber_stress(a, a), now, 1e-9 * now) << "axis " << a;
    EXPECT_NEAR(m.boundary_stress[a], engine, 1e-9 * engine);
    EXPECT_NEAR(m.wall_stress[a], 0.0, 0.0);
  }
  EXPECT_NEAR(w->cell().contact_stress(0, 1), 0.0, 1e-9 * w->cell().contact_stress(0, 0));
  EXPECT_EQ(m.contacts, 3u * 64u);
  double u_max = 0;
  for (const Vec3& u : w->particles().v) u_max = std::max(u_max, norm(u));
  const double affine_speed = strain.y / (steps * w->time_step()) * h_now(1, 1);
  EXPECT_LT(u_max, 1e-8 * affine_speed) << "an affinely deformed lattice has no fluctuation";
  EXPECT_NEAR(m.void_ratio, (h_now(0, 0) * h_now(1, 1) * h_now(2, 2) - 64 * 4.0 / 3.0 * M_PI * R * R * R) /
                                (64 * 4.0 / 3.0 * M_PI * R * R * R),
              1e-12);
}

TEST(PeriodicCell, SimpleShearOfASimpleCubicLatticeGivesTheAnalyticShearStress) {
  // Overlapped lattice (spacing a), rotations held (1/I = 0) so that it stays affine; the cell
  // is sheared by L_xy = γ̇. A contact along y sees the relative velocity (γ̇·a, 0, 0) and its
  // shear spring reaches −k_s·γ·a along x; its normal force F_n = k_n(2R − a) tilts by γ. Per
  // sphere volume a³: σ_xy = Σ f_x·d_y / V = γ·(F_n − k_s·a)/a² (compression positive), to
  // first order in γ.
  const double R = 1e-3, a = 1.998e-3, kn = 3e7, ks = 1e7;
  Lattice l = simple_cubic(4, R, {a, a, a});
  WorldDef def;
  def.particle_law = LinearSpringCoulomb{.k_n = kn, .k_s = ks, .mu = 0.5};
  auto w = World::create(def, l.spheres, l.cell);
  ASSERT_TRUE(w) << w.error().message;
  for (double& inv_I : w->particles_mutable().inv_I) inv_I = 0.0;
  const int steps = 500;
  const double gamma = 1e-4;
  w->cell().velocity_gradient(0, 1) = gamma / (steps * w->time_step());
  ASSERT_TRUE(w->step(steps));
  const double fn = kn * (2 * R - a);
  const double expected = gamma * (fn - ks * a) / (a * a);
  const Measures m = w->measure();
  EXPECT_NEAR(m.love_weber_stress(0, 1), expected, 2e-3 * std::abs(expected));
  EXPECT_NEAR(w->cell().h(0, 1), gamma * 4 * a, 1e-12 * a);
  EXPECT_LT(m.sliding_fraction, 1e-12);
}

TEST(PeriodicCell, ServoReachesAnIsotropicStress) {
  Lattice l = simple_cubic(4, 1e-3, {2.02e-3, 2.02e-3, 2.02e-3});  // loose: no contacts yet
  WorldDef def;
  def.local_damping = 0.7;
  auto w = World::create(def, l.spheres, l.cell);
  ASSERT_TRUE(w) << w.error().message;
  const double target = 200e3;
  const std::array<CellAxisCommand, 3> cmd{{{true, target}, {true, target}, {true, target}}};
  w->add_end_of_step_hook([&](World& world) {
    set_axial_rates(world.cell(), cell_servo_rates(world.cell(), cmd, 0.5, cell_max_strain_rates(world.cell(), 0.5),
                                                   world.time_step()));
  });
  ASSERT_TRUE(w->step(20000));
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(w->cell().contact_stress(a, a), target, 1e-3 * target) << a;
  // σ = k_n(2R − a)/a² at equilibrium gives the spacing.
  const double a = w->cell().h(0, 0) / 4;
  EXPECT_NEAR(3e7 * (2e-3 - a) / (a * a), target, 2e-3 * target);
}

class ThorntonFcc : public ::testing::TestWithParam<double> {};

TEST_P(ThorntonFcc, PeakStressRatioIsTwoOnePlusMuOverOneMinusMu) {
  // Thornton (1979): a face-centred cubic array of equal spheres compressed along a cube axis at
  // constant lateral stress slides on its inclined contacts once the in-plane (xy) contacts have
  // unloaded, at σ1/σ3 = 2(1 + μ)/(1 − μ). Periodic cell of 3³ unit cubes (108 spheres);
  // consolidated isotropically by the cell servo, then strain-controlled along z while x, y
  // servo to the lateral stress.
  const double mu = GetParam();
  const double R = 1e-3, c = 2 * std::sqrt(2.0) * R * (1 - 1e-5);  // overlap near the ~100 kPa state
  Lattice l = face_centred_cubic(3, R, c);
  WorldDef def;
  def.particle_law = LinearSpringCoulomb{.k_n = 3e7, .k_s = 1e7, .mu = mu};
  def.local_damping = 0.7;
  auto w = World::create(def, l.spheres, l.cell);
  ASSERT_TRUE(w) << w.error().message;
  const double p = 100e3;
  double axial_rate = 0;  // 0: isotropic consolidation
  w->add_end_of_step_hook([&](World& world) {
    const std::array<CellAxisCommand, 3> cmd{{{true, p}, {true, p}, {axial_rate == 0, p, axial_rate}}};
    set_axial_rates(world.cell(), cell_servo_rates(world.cell(), cmd, 0.5, cell_max_strain_rates(world.cell(), 0.5),
                                                   world.time_step()));
  });
  ASSERT_TRUE(w->step(5000));
  for (int a = 0; a < 3; ++a) ASSERT_NEAR(w->cell().contact_stress(a, a), p, 0.01 * p);
  const double h0 = w->cell().h(2, 2);
  axial_rate = 0.02 / (40000 * w->time_step());  // 2 % axial strain over 40 000 steps
  double peak = 0;
  for (int k = 0; k < 400; ++k) {
    ASSERT_TRUE(w->step(100));
    const Mat3& s = w->cell().contact_stress;
    peak = std::max(peak, s(2, 2) / (0.5 * (s(0, 0) + s(1, 1))));
  }
  EXPECT_GT((h0 - w->cell().h(2, 2)) / h0, 0.019);
  const double expected = 2 * (1 + mu) / (1 - mu);
  RecordProperty("peak_ratio", std::to_string(peak));
  EXPECT_NEAR(peak, expected, 0.02 * expected) << "mu = " << mu;
}

INSTANTIATE_TEST_SUITE_P(TwoFrictions, ThorntonFcc, ::testing::Values(0.2, 0.5));
