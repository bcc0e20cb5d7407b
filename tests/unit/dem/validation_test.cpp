// Bad input is a clear error, never a crash or a silent NaN.
#include <gtest/gtest.h>

#include <limits>

#include "support/scenes.hpp"

using namespace grainlab;
using namespace grainlab::dem;

namespace {
std::string create_error(const WorldDef& def, std::vector<SphereInit> s, WallBox box = test::cube_box(0.01)) {
  auto w = World::create(def, s, box);
  return w ? std::string() : w.error().message;
}
const std::vector<SphereInit> one = {{{0.005, 0.005, 0.005}, 0.5e-3, 2500}};
}  // namespace

TEST(BadInput, ParametersOutOfRange) {
  WorldDef def;
  def.particle_law = LinearSpringCoulomb{.k_n = 0};
  EXPECT_NE(create_error(def, one).find("k_n"), std::string::npos);
  def.particle_law = LinearSpringCoulomb{.k_s = -1};
  EXPECT_NE(create_error(def, one).find("k_s"), std::string::npos);
  def.particle_law = LinearSpringCoulomb{.mu = -0.1};
  EXPECT_NE(create_error(def, one).find("mu"), std::string::npos);
  def = WorldDef{};
  def.local_damping = 1.0;
  EXPECT_NE(create_error(def, one).find("local_damping"), std::string::npos);
  def.local_damping = -0.1;
  EXPECT_NE(create_error(def, one).find("local_damping"), std::string::npos);
  def = WorldDef{};
  def.wall_law = LinearSpringCoulomb{.damping_normal = 1.0};
  EXPECT_NE(create_error(def, one).find("damping_normal"), std::string::npos);
}

TEST(BadInput, SpheresAndBox) {
  WorldDef def;
  auto s = one;
  s[0].r = 0;
  EXPECT_NE(create_error(def, s).find("radius"), std::string::npos);
  s = one;
  s[0].x.y = 0.02;
  EXPECT_NE(create_error(def, s).find("outside"), std::string::npos);
  s = one;
  s[0].x.z = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(create_error(def, s).find("non-finite"), std::string::npos);
  s = one;
  s[0].v.x = std::numeric_limits<double>::infinity();
  EXPECT_NE(create_error(def, s).find("non-finite"), std::string::npos);
  WallBox bad = test::cube_box(0.01);
  bad.hi.x = -1;
  EXPECT_NE(create_error(def, one, bad).find("lo"), std::string::npos);
}

TEST(BadInput, TimeStepAboveCritical) {
  WorldDef def;
  auto w = World::create(def, one, test::cube_box(0.01));
  ASSERT_TRUE(w);
  def.time_step = 1.01 * w->critical_time_step();
  EXPECT_NE(create_error(def, one).find("critical"), std::string::npos);
  def.time_step = 0.99 * w->critical_time_step();
  EXPECT_EQ(create_error(def, one), "");
}

TEST(BadInput, RunawayStateStopsWithAnError) {
  // Pushing a wall through the spheres at an absurd speed: the run must stop with a message,
  // not return NaN silently.
  WorldDef def;
  auto box = test::cube_box(0.004);
  auto s = test::random_cloud(50, 0.3e-3, 0.4e-3, box, 1);
  auto w = World::create(def, s, box);
  ASSERT_TRUE(w);
  w->particles_mutable().x[0].x = std::numeric_limits<double>::quiet_NaN();
  auto r = w->step(10);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("non-finite"), std::string::npos);
}

TEST(ContactLawRegistry, BuildsByNameAndRejectsUnknownKeys) {
  auto law = make_contact_law("linear", {{"kn_N_per_m", 2e7}, {"mu", 0.3}, {"dashpot_mode", std::string("no_tension")}});
  ASSERT_TRUE(law) << law.error().message;
  EXPECT_EQ(std::get<LinearSpringCoulomb>(*law).k_n, 2e7);
  EXPECT_EQ(std::get<LinearSpringCoulomb>(*law).dashpot_mode, DashpotMode::NoTension);
  auto bad_key = make_contact_law("linear", {{"kn", 2e7}});
  ASSERT_FALSE(bad_key);
  EXPECT_NE(bad_key.error().message.find("'kn'"), std::string::npos);
  auto bad_name = make_contact_law("hertz-ish", {});
  ASSERT_FALSE(bad_name);
  EXPECT_NE(bad_name.error().message.find("linear"), std::string::npos);
}

TEST(ContactLawRegistry, ParamsRoundTripAndEveryKeyIsDeclared) {
  // Writer and reader are one vocabulary: a law's params build the same law, and each param is a
  // key the registry declares (so a config reader can ask for exactly those).
  const ContactLaw l = LinearSpringCoulomb{.k_n = 4e7, .k_s = 2e7, .mu = 0.3, .damping_normal = 0.2,
                                           .damping_shear = 0.1, .dashpot_mode = DashpotMode::NoTension,
                                           .rolling = {.mu_r = 0.1, .stiffness_factor = 0.5, .damping = 0.2}};
  EXPECT_EQ(contact_law_name(l), "linear");
  const LawParams p = contact_law_params(l);
  auto back = make_contact_law(contact_law_name(l), p);
  ASSERT_TRUE(back) << back.error().message;
  const auto& b = std::get<LinearSpringCoulomb>(*back);
  EXPECT_EQ(b.k_n, 4e7);
  EXPECT_EQ(b.k_s, 2e7);
  EXPECT_EQ(b.mu, 0.3);
  EXPECT_EQ(b.damping_normal, 0.2);
  EXPECT_EQ(b.damping_shear, 0.1);
  EXPECT_EQ(b.dashpot_mode, DashpotMode::NoTension);
  EXPECT_EQ(b.rolling.mu_r, 0.1);
  EXPECT_EQ(b.rolling.stiffness_factor, 0.5);
  EXPECT_EQ(b.rolling.damping, 0.2);
  const auto keys = contact_law_keys("linear");
  ASSERT_EQ(keys.size(), p.size());
  for (const LawKey& k : keys) EXPECT_TRUE(p.count(k.name)) << k.name;
  // A law without rolling resistance writes no rolling keys (its records read as before).
  const LawParams plain = contact_law_params(LinearSpringCoulomb{});
  EXPECT_EQ(plain.count("rolling_friction"), 0u);
  EXPECT_EQ(plain.size(), keys.size() - 3);
  // The wall law drops the rolling resistance, and a world refuses it at the walls.
  EXPECT_FALSE(rolling_resistance(without_rolling(l)).on());
  WorldDef def;
  def.wall_law = l;
  ASSERT_FALSE(def.validate());
  EXPECT_NE(def.validate().error().message.find("rolling"), std::string::npos);
  EXPECT_TRUE(contact_law_keys("hertz-ish").empty());
  // Friction: read and replaced, everything else kept.
  EXPECT_EQ(friction(l), 0.3);
  const ContactLaw w = with_friction(l, 0.0);
  EXPECT_EQ(friction(w), 0.0);
  EXPECT_EQ(std::get<LinearSpringCoulomb>(w).k_n, 4e7);
}
