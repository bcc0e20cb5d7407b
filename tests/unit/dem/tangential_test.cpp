// Tangential loading of one contact: elastic branch of slope k_s, then sliding at μ·F_n.
#include <gtest/gtest.h>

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
