// The Hertz–Mindlin law (dem/laws/hertz_mindlin.hpp) against Hertz's and Mindlin's analytic
// results: the duration and the largest overlap of a head-on impact, the rebound without and with
// damping, and the tangential stiffness 8·G*·a under a constant normal load.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/scratch.hpp"
#include "support/scenes.hpp"

using namespace grainlab;
using namespace grainlab::dem;

namespace {

constexpr double rho = 2500.0, rad = 0.45e-3;
const double mass = rho * 4.0 / 3.0 * std::numbers::pi * rad * rad * rad;

HertzMindlin glass(double restitution = 1.0) {
  return HertzMindlin{.youngs_modulus = 63e9, .poisson_ratio = 0.23, .mu = 0.5, .restitution = restitution};
}

struct Impact {
  double duration, max_overlap, rebound_ratio;
};

// Two equal spheres approaching head-on at relative speed v; steps of dt until they separate.
Impact head_on(const HertzMindlin& law, double v, double dt) {
  WorldDef def;
  def.particle_law = law;
  def.wall_law = law;
  def.time_step = dt;
  std::vector<SphereInit> s = {{{0.01 - rad - 1e-12, 0.01, 0.01}, rad, rho, {0.5 * v, 0, 0}},
                               {{0.01 + rad + 1e-12, 0.01, 0.01}, rad, rho, {-0.5 * v, 0, 0}}};
  auto w = World::create(def, s, test::cube_box(0.02));
  EXPECT_TRUE(w) << (w ? "" : w.error().message);
  int in_contact = 0;
  bool started = false;
  double max_overlap = 0;
  for (int k = 0; k < 200000; ++k) {
    EXPECT_TRUE(w->step());
    const auto& p = w->particles();
    const double overlap = 2 * rad - norm(p.x[1] - p.x[0]);
    if (overlap > 0) {
      started = true;
      ++in_contact;
      max_overlap = std::max(max_overlap, overlap);
    } else if (started) {
      break;
    }
  }
  const auto& p = w->particles();
  const double v_after = std::abs(p.v[1].x - p.v[0].x);
  return {in_contact * dt, max_overlap, v_after / v};
}

}  // namespace

TEST(HertzImpact, DurationAndLargestOverlapAreHertzs) {
  // δ_max = (15·m*·v²/(16·E*·sqrt(R*)))^(2/5); t_c = 2·(δ_max/v)·∫₀¹ du/sqrt(1 − u^(5/2)), the
  // integral being (2/5)·B(2/5, 1/2) = 1.4716.
  const HertzMindlin law = glass();
  const double v = 0.1, m_eff = mass / 2, r_eff = rad / 2;
  const double d_max = std::pow(15.0 * m_eff * v * v / (16.0 * law.e_star() * std::sqrt(r_eff)), 0.4);
  const double integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  const double t_c = 2.0 * d_max / v * integral;
  const Impact r = head_on(law, v, t_c / 4000);
  RecordProperty("duration_over_hertz", std::to_string(r.duration / t_c));
  RecordProperty("overlap_over_hertz", std::to_string(r.max_overlap / d_max));
  EXPECT_NEAR(r.duration / t_c, 1.0, 0.01);
  EXPECT_NEAR(r.max_overlap / d_max, 1.0, 0.01);
  // Undamped: the spheres leave as fast as they came.
  EXPECT_NEAR(r.rebound_ratio, 1.0, 1e-3);
  // The law's own bound is below the contact's duration by far (a stiffer impact would need more).
  EXPECT_LT(law.critical_time_step(mass, 0.4 * mass * rad * rad, rad), 0.1 * t_c);
}

TEST(HertzImpact, DampedReboundIsIndependentOfTheImpactSpeed) {
  // The Tsuji form (damping ∝ sqrt(S_n) ∝ δ^(1/4)) makes the impact self-similar in the speed:
  // δ scales as v^(4/5) and both force terms alike, so the realised restitution e_r does not
  // depend on v (the point of the form). e_r is not the nominal e, because β(e) is the linear
  // model's relation: measured here e_r = 0.902, 0.718, 0.550 for e = 0.9, 0.7, 0.5 (LIGGGHTS's
  // model has the same offset; docs/dem.md). Checked: speed independence to 0.5 %, e_r
  // monotonic in e, and within the measured offset (+0.3 %, +2.6 %, +10 %, with a margin).
  double previous = 1.0;
  for (double e : {0.9, 0.7, 0.5}) {
    const Impact slow = head_on(glass(e), 0.1, 2e-9), fast = head_on(glass(e), 1.0, 1e-9);
    RecordProperty("rebound_e" + std::to_string(e), std::to_string(slow.rebound_ratio));
    EXPECT_NEAR(fast.rebound_ratio, slow.rebound_ratio, 0.005 * slow.rebound_ratio) << "e = " << e;
    EXPECT_LT(slow.rebound_ratio, previous);
    EXPECT_GE(slow.rebound_ratio, e);
    EXPECT_LT(slow.rebound_ratio, e * (1.0 + 0.25 * (1.0 - e)));
    previous = slow.rebound_ratio;
  }
}

TEST(MindlinTangential, StiffnessIsEightGStarTimesTheContactRadius) {
  // Both spheres kinematic (1/m = 0): one at rest, the other pressed in by δ and moved sideways
  // at a constant speed. Below the Coulomb limit F_s = 8·G*·a·u, a = sqrt(R*·δ).
  const HertzMindlin law = glass();
  const double delta = 2e-6, vt = 1e-4, dt = 1e-8;
  WorldDef def;
  def.particle_law = law;
  def.wall_law = law;
  def.time_step = dt;
  std::vector<SphereInit> s = {{{0.01, 0.01, 0.01}, rad, rho}, {{0.01 + 2 * rad - delta, 0.01, 0.01}, rad, rho, {0, vt, 0}}};
  auto w = World::create(def, s, test::cube_box(0.02));
  ASSERT_TRUE(w) << w.error().message;
  for (std::size_t k = 0; k < 2; ++k) w->particles_mutable().inv_m[k] = w->particles_mutable().inv_I[k] = 0.0;
  const int steps = 200;
  ASSERT_TRUE(w->step(steps));
  double fs = 0, fn = 0;
  w->for_each_contact([&](const ContactView& c) {
    fn = dot(c.force, c.normal);
    fs = norm(c.force - fn * c.normal);
  });
  const double r_eff = rad / 2, u = vt * steps * dt;
  const double kt = 8.0 * law.g_star() * std::sqrt(r_eff * delta);
  EXPECT_NEAR(fs, kt * u, 0.005 * kt * u);
  EXPECT_NEAR(fn, 4.0 / 3.0 * law.e_star() * std::sqrt(r_eff) * std::pow(delta, 1.5), 1e-3 * fn);
  EXPECT_LT(fs, law.mu * fn);  // still sticking
}

TEST(HertzLaw, RegistryRowReadsValidatesAndWritesItsKeys) {
  auto law = make_contact_law("hertz_mindlin", {{"youngs_modulus_Pa", 70e9}, {"poisson_ratio", 0.2}, {"mu", 0.3}});
  ASSERT_TRUE(law) << law.error().message;
  EXPECT_EQ(contact_law_name(*law), "hertz_mindlin");
  const LawParams p = contact_law_params(*law);
  EXPECT_EQ(std::get<double>(p.at("youngs_modulus_Pa")), 70e9);
  EXPECT_EQ(std::get<double>(p.at("restitution")), 1.0);
  EXPECT_EQ(friction(*law), 0.3);
  auto back = make_contact_law("hertz_mindlin", p);
  ASSERT_TRUE(back);
  EXPECT_EQ(contact_law_params(*back), p);
  auto bad = make_contact_law("hertz_mindlin", {{"poisson_ratio", 0.6}});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("poisson_ratio"), std::string::npos) << bad.error().message;
  auto unknown = make_contact_law("hertz_mindlin", {{"kn_N_per_m", 3e7}});
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("kn_N_per_m"), std::string::npos);
  // δ(F) inverts F(δ), and the stiffness at that force is the tangent 2·E*·a.
  const HertzMindlin h = glass();
  const double r_eff = 2e-4, f = 0.37;
  const double d = h.overlap_at_force(f, r_eff);
  EXPECT_NEAR(4.0 / 3.0 * h.e_star() * std::sqrt(r_eff) * std::pow(d, 1.5), f, 1e-12 * f);
  EXPECT_NEAR(stiffness_at_force(ContactLaw{h}, f, r_eff), 2.0 * h.e_star() * std::sqrt(r_eff * d), 1e-9 * f / d);
}

TEST(HertzLaw, ACheckpointKeepsTheLaw) {
  WorldDef def;
  def.particle_law = glass(0.8);
  def.wall_law = with_friction(def.particle_law, 0.0);
  std::vector<SphereInit> s = {{{0.005, 0.005, 0.005}, rad, rho}};
  auto w = World::create(def, s, test::cube_box(0.01));
  ASSERT_TRUE(w) << w.error().message;
  const auto path = test::scratch_dir("hertz") / "hertz.ckpt";
  ASSERT_TRUE(w->save_checkpoint(path));
  auto back = World::load_checkpoint(path);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(contact_law_name(back->def().particle_law), "hertz_mindlin");
  EXPECT_EQ(contact_law_params(back->def().particle_law), contact_law_params(def.particle_law));
  std::filesystem::remove(path);
}
