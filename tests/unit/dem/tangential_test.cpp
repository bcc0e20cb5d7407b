// Tangential loading of one contact: elastic branch of slope k_s, then sliding at μ·F_n.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "dem/laws/contact_geometry.hpp"
#include "support/scenes.hpp"

using namespace grainlab;
using namespace grainlab::dem;

TEST(TangentialLoading, ElasticBranchThenCoulombSliding) {
  const double kn = 3.0e7, ks = 1.0e7, mu = 0.453, r = 0.5e-3, overlap = 1e-6;
  WorldDef def;
  def.particle_law = LinearSpringCoulomb{.k_n = kn, .k_s = ks, .mu = mu};
  def.time_step = 1e-8;
  // Sphere b sits above sphere a with a fixed overlap and is driven sideways at constant speed.
  const double vt = 1.0;
  std::vector<SphereInit> s = {{{0.01, 0.01, 0.01}, r, 2500},
                               {{0.01, 0.01, 0.01 + 2 * r - overlap}, r, 2500, {vt, 0, 0}}};
  auto w = World::create(def, s, test::cube_box(0.02));
  ASSERT_TRUE(w);
  for (auto& im : w->particles_mutable().inv_m) im = 0.0;  // kinematically driven
  for (auto& iI : w->particles_mutable().inv_I) iI = 0.0;
  const double fn = kn * overlap;
  const double u_slip = mu * fn / ks;  // tangential displacement where sliding starts
  int checked_elastic = 0, checked_sliding = 0;
  for (int k = 1; k <= 400; ++k) {
    ASSERT_TRUE(w->step());
    const double u = vt * def.time_step * k;
    double ft = 0, fnn = 0;
    w->for_each_contact([&](const ContactView& c) {
      fnn = dot(c.force, c.normal);
      ft = norm(c.force - fnn * c.normal);
    });
    // The overlap shrinks by O(u²/2r) as b moves sideways: compare with the current F_n. The
    // contact view uses the positions after the step, one increment (Δθ ≈ 1e-5) past the force.
    // The one contact is counted as sliding exactly when its spring was capped.
    const double sliding = w->measure().sliding_fraction;
    if (u < 0.9 * u_slip) {
      EXPECT_NEAR(ft / (ks * u), 1.0, 0.01) << "u = " << u;
      EXPECT_EQ(sliding, 0.0) << "u = " << u;
      ++checked_elastic;
    } else if (u > 1.1 * u_slip) {
      EXPECT_NEAR(ft / (mu * fnn), 1.0, 1e-4) << "u = " << u;
      EXPECT_EQ(sliding, 1.0) << "u = " << u;
      ++checked_sliding;
    }
  }
  EXPECT_GT(checked_elastic, 20);
  EXPECT_GT(checked_sliding, 20);
}

// The spring rotation (dem/laws/contact_geometry.hpp): over random springs, tilts of the normal
// from 1e-9 to 0.1 rad and twists, the rotated spring keeps its magnitude and lies in the plane
// ⟂ n to a few roundings (1e-15 of |fs|, about 5 ulp), and it turns by the twist about n: its
// component along n × fs0' (fs0' the projected spring) is θ·|fs| to first order.
TEST(SpringRotation, KeepsTheMagnitudeInTheNewTangentPlane) {
  std::uint64_t state = 12345;
  auto uniform = [&state] {  // xorshift: a fixed sequence, no library dependence
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  auto unit = [](const Vec3& v) { return v * (1.0 / norm(v)); };
  for (int k = 0; k < 20000; ++k) {
    const double tilt = std::pow(10.0, -9.0 + 8.0 * uniform());
    const Vec3 n0 = unit(Vec3{uniform() - 0.5, uniform() - 0.5, uniform() - 0.5});
    Vec3 fs = cross(n0, Vec3{uniform() - 0.5, uniform() - 0.5, uniform() - 0.5});
    fs *= 0.01 + uniform();
    const Vec3 axis = unit(cross(n0, Vec3{uniform() - 0.5, uniform() - 0.5, uniform() - 0.5}));
    const Vec3 n = unit(n0 + tilt * axis);
    const double twist = (uniform() - 0.5) * tilt;
    Vec3 got = fs;
    rotate_spring(got, n, twist);
    const double mag = norm(fs);
    ASSERT_NEAR(norm(got), mag, 1e-15 * mag) << "k = " << k << ", tilt " << tilt;
    ASSERT_LE(std::abs(dot(got, n)), 1e-15 * mag) << "k = " << k;
    const Vec3 projected = fs - dot(fs, n) * n;
    const double turned = dot(got, unit(cross(n, projected))) / mag;  // sin of the twist angle
    ASSERT_NEAR(turned, twist, 2.0 * twist * twist + 1e-15) << "k = " << k;
  }
}
