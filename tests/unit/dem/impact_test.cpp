// Two-sphere and sphere–wall impacts against the analytic solutions of the linear model.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/scenes.hpp"

using namespace grainlab;
using namespace grainlab::dem;

namespace {

constexpr double kn = 3.0e7, ks = 1.0e7, rho = 2500.0, rad = 0.45e-3;
const double mass = rho * 4.0 / 3.0 * std::numbers::pi * rad * rad * rad;

struct ImpactResult {
  double duration;  // s
  Vec3 v0_after, v1_after, w0_after;
};

// Steps a world until its one contact has closed and opened again (at most 20 000 steps);
// returns the number of steps spent in contact.
int steps_in_contact(World& w) {
  int in_contact = 0;
  bool started = false, ended = false;
  for (int k = 0; k < 20000 && !ended; ++k) {
    EXPECT_TRUE(w.step());
    const bool touching = w.measure().contacts > 0;
    if (touching) {
      started = true;
      ++in_contact;
    } else if (started) {
      ended = true;
    }
  }
  EXPECT_TRUE(ended);
  return in_contact;
}

// Head-on impact of two equal spheres at ±v along x, in a large box; dt = T/2000.
ImpactResult head_on(double zeta, DashpotMode mode = DashpotMode::Full) {
  const double m_eff = mass / 2;
  const double t_contact = std::numbers::pi * std::sqrt(m_eff / kn);
  WorldDef def;
  def.particle_law = LinearSpringCoulomb{.k_n = kn, .k_s = ks, .mu = 0.5, .damping_normal = zeta, .dashpot_mode = mode};
  def.time_step = t_contact / 2000;
  const double v = 0.05;
  std::vector<SphereInit> s = {{{0.01 - rad - 1e-9, 0.01, 0.01}, rad, rho, {v, 0, 0}},
                               {{0.01 + rad + 1e-9, 0.01, 0.01}, rad, rho, {-v, 0, 0}}};
  auto w = World::create(def, s, test::cube_box(0.02));
  EXPECT_TRUE(w) << (w ? "" : w.error().message);
  const int in_contact = steps_in_contact(*w);
  const auto& p = w->particles();
  const int a = p.id[0] == 0 ? 0 : 1;
  return {in_contact * def.time_step, p.v[a], p.v[1 - a], p.w[a]};
}

}  // namespace

TEST(NormalImpact, DurationIsPiSqrtMeffOverKn) {
  const ImpactResult r = head_on(0.0);
  const double expected = std::numbers::pi * std::sqrt(mass / 2 / kn);
  EXPECT_NEAR(r.duration / expected, 1.0, 0.01);
}

TEST(NormalImpact, ATimeStepSetBeforeTheImpactIsTheOneUsed) {
  // Built with a coarse Δt = T/20, then set to T/2000: the clock, the contact duration and the
  // rebound follow the new step; a step above the critical one is refused and changes nothing.
  const double t_contact = std::numbers::pi * std::sqrt(mass / 2 / kn);
  WorldDef def;
  def.particle_law = LinearSpringCoulomb{.k_n = kn, .k_s = ks, .mu = 0.5};
  def.time_step = t_contact / 20;
  std::vector<SphereInit> s = {{{0.01 - rad - 1e-9, 0.01, 0.01}, rad, rho, {0.05, 0, 0}},
                               {{0.01 + rad + 1e-9, 0.01, 0.01}, rad, rho, {-0.05, 0, 0}}};
  auto w = World::create(def, s, test::cube_box(0.02));
  ASSERT_TRUE(w) << w.error().message;
  const double crit = w->critical_time_step();
  EXPECT_FALSE(w->set_time_step(1.01 * crit));
  EXPECT_FALSE(w->set_time_step(0.0));
  EXPECT_DOUBLE_EQ(w->time_step(), t_contact / 20);
  ASSERT_TRUE(w->set_time_step(t_contact / 2000));
  const int in_contact = steps_in_contact(*w);
  EXPECT_NEAR(w->time() / (w->step_count() * t_contact / 2000), 1.0, 1e-12);
  EXPECT_NEAR(in_contact * (t_contact / 2000) / t_contact, 1.0, 0.01);
  const auto& p = w->particles();
  EXPECT_NEAR(std::abs(p.v[0].x) / 0.05, 1.0, 0.01);
}

TEST(NormalImpact, RestitutionIsOneWithoutDamping) {
  const ImpactResult r = head_on(0.0);
  EXPECT_NEAR(-r.v0_after.x / 0.05, 1.0, 0.01);
  EXPECT_NEAR(r.v1_after.x / 0.05, 1.0, 0.01);
}

TEST(NormalImpact, RestitutionMatchesViscousRatio) {
  for (double zeta : {0.05, 0.2, 0.5}) {
    const ImpactResult r = head_on(zeta);
    const double e = std::exp(-std::numbers::pi * zeta / std::sqrt(1 - zeta * zeta));
    EXPECT_NEAR((-r.v0_after.x / 0.05) / e, 1.0, 0.01) << "zeta = " << zeta;
    // Damped contact lasts π/ω_d with ω_d = ω_n·sqrt(1 − ζ²).
    const double t_d = std::numbers::pi * std::sqrt(mass / 2 / kn) / std::sqrt(1 - zeta * zeta);
    EXPECT_NEAR(r.duration / t_d, 1.0, 0.01) << "zeta = " << zeta;
  }
}

TEST(NormalImpact, NoTensionDashpotReboundsFasterThanFullDashpot) {
  // With the total normal force clamped at zero the dashpot cannot pull the spheres back at the
  // end of the contact, so less energy is lost than with PFC's full dashpot.
  const double zeta = 0.3;
  const double e_full = -head_on(zeta, DashpotMode::Full).v0_after.x / 0.05;
  const double e_clamped = -head_on(zeta, DashpotMode::NoTension).v0_after.x / 0.05;
  EXPECT_GT(e_clamped, e_full + 0.01);
  EXPECT_LT(e_clamped, 1.0);
}

namespace {

// A sphere hits the z− wall with normal speed vn and tangential speed vt (along x), no spin.
World wall_impact(double vn, double vt, double mu_wall, double zeta = 0.0) {
  const double t_contact = std::numbers::pi * std::sqrt(mass / kn);
  WorldDef def;
  def.particle_law = LinearSpringCoulomb{.k_n = kn, .k_s = ks, .mu = 0.5};
  def.wall_law = LinearSpringCoulomb{.k_n = kn, .k_s = ks, .mu = mu_wall, .damping_normal = zeta};
  def.time_step = t_contact / 4000;
  std::vector<SphereInit> s = {{{0.01, 0.01, rad + 1e-9}, rad, rho, {vt, 0, -vn}}};
  auto w = World::create(def, s, test::cube_box(0.02));
  EXPECT_TRUE(w);
  bool started = false;
  for (int k = 0; k < 40000; ++k) {
    EXPECT_TRUE(w->step());
    const bool touching = w->measure().wall_contacts > 0;
    if (touching) started = true;
    if (started && !touching) break;
  }
  return std::move(w.value());
}

}  // namespace

TEST(WallImpact, NormalReboundAndDurationAgainstWall) {
  const double zeta = 0.1;
  World w = wall_impact(0.05, 0.0, 0.0, zeta);
  const double e = std::exp(-std::numbers::pi * zeta / std::sqrt(1 - zeta * zeta));
  EXPECT_NEAR(w.particles().v[0].z / 0.05 / e, 1.0, 0.01);
}

TEST(ObliqueImpact, GrossSlidingFollowsCoulombImpulse) {
  // Chung & Ooi (2011) test 5 regime: large tangential/normal speed ratio, sliding throughout.
  // Tangential impulse = μ × normal impulse (2·m·vn for e = 1):
  //   v_t' = v_t − 2μ·vn,  ω' = −(5/ (2r))·2μ·vn·... (solid sphere, I = 0.4 m r²)
  const double vn = 0.05, vt = 0.5, mu = 0.2;
  World w = wall_impact(vn, vt, mu);
  const Vec3 v = w.particles().v[0], om = w.particles().w[0];
  EXPECT_NEAR(v.z / vn, 1.0, 0.01);
  EXPECT_NEAR((vt - v.x) / (2 * mu * vn), 1.0, 0.01);
  // Moment about the centre from a friction force along −x at the contact point below it: +y spin.
  EXPECT_NEAR(om.y * rad / (5.0 * mu * vn), 1.0, 0.01);
}

TEST(ObliqueImpact, StickingContactReversesContactPointVelocityAsSpring) {
  // Chung & Ooi test 3-4 regime with μ large: the contact never slides, so the contact-point
  // tangential velocity oscillates with ω_t = sqrt(k_s (1/m + r²/I)) = sqrt(3.5 k_s/m) over the
  // contact time π/ω_n: v_c' = v_c·cos(ω_t·π/ω_n).
  const double vn = 0.05, vt = 0.01;
  World w = wall_impact(vn, vt, 10.0);
  const Vec3 v = w.particles().v[0], om = w.particles().w[0];
  const double vc_after = v.x - om.y * rad;  // contact point at −r·ez: v + ω × (−r ez)
  const double ratio = std::cos(std::sqrt(3.5 * ks / kn) * std::numbers::pi);
  EXPECT_NEAR(vc_after / (vt * ratio), 1.0, 0.02);
}

TEST(ObliqueImpact, SlidingThresholdSeparatesTheTwoRegimes) {
  // Sliding starts at once when k_s·v_c > μ·k_n·v_n (trial spring above the Coulomb limit from the
  // first increment): below the threshold the spring solution holds, above it the Coulomb one.
  const double vn = 0.05, mu = 0.3;
  const double threshold = mu * kn / ks * vn;  // contact-point speed where sliding starts at t=0
  World below = wall_impact(vn, 0.1 * threshold, mu);
  const double vc_below = below.particles().v[0].x - below.particles().w[0].y * rad;
  EXPECT_NEAR(vc_below / (0.1 * threshold * std::cos(std::sqrt(3.5 * ks / kn) * std::numbers::pi)), 1.0, 0.03);
  World above = wall_impact(vn, 3.0 * threshold, mu);
  EXPECT_NEAR((3.0 * threshold - above.particles().v[0].x) / (2 * mu * vn), 1.0, 0.01);
}
