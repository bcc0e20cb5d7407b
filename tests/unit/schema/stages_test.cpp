#include "schema/stages.hpp"

#include <gtest/gtest.h>

#include <string>

namespace grainlab::schema {
namespace {

config::Config parsed(const std::string& text) {
  auto c = config::Config::parse(text, "s.toml");
  EXPECT_TRUE(c) << (c ? "" : c.error().message);
  return std::move(c).value();
}

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

TEST(Stages, ATestTableOverridesTheSharedShearKeyByKey) {
  auto c = parsed(
      "[shear]\np0_kPa = 200\nfinal_strain = 0.3\nstrain_rate_per_s = 0.5\nservo_relaxation = 0.25\n"
      "[tests.t1]\np0_kPa = 100\ninertial_number = 1e-4\n");
  auto shared = read_shear(c, "shear", triaxial::ShearDef{});
  ASSERT_TRUE(shared) << shared.error().message;
  EXPECT_DOUBLE_EQ(shared->p0, 200e3);
  EXPECT_DOUBLE_EQ(shared->strain_rate, 0.5);
  auto t = read_shear(c, "tests.t1", *shared);
  ASSERT_TRUE(t) << t.error().message;
  EXPECT_DOUBLE_EQ(t->p0, 100e3);             // its own
  EXPECT_DOUBLE_EQ(t->final_strain, 0.3);     // the shared one
  EXPECT_DOUBLE_EQ(t->servo.relaxation, 0.25);
  // The test's inertial number replaces the shared rate: the two exclude each other.
  EXPECT_DOUBLE_EQ(t->strain_rate, 0.0);
  EXPECT_DOUBLE_EQ(t->inertial_number, 1e-4);
  EXPECT_TRUE(t->validate());
  EXPECT_TRUE(c.check_unknown());
}

TEST(Stages, TheWritersUseTheReadersKeysAndReadBackTheSame) {
  triaxial::ConsolidationDef cd;
  cd.stress_tolerance = 0.002;
  cd.unbalanced_tolerance = 4e-3;
  cd.servo = {0.3, 0.2, 50};
  cd.max_steps = 123456;
  cd.settle_inertial_times = 40;
  cd.settle_e_change = 2e-5;
  cd.rest_check_inertial_times = 5;
  cd.relax_inertial_times = 3;
  cd.relax_damping = 0.2;
  triaxial::ShearDef sd;
  sd.p0 = 250e3;
  sd.final_strain = 0.15;
  sd.strain_rate = 0;
  sd.inertial_number = 2e-4;
  sd.output_interval = 0.004;
  sd.servo = {0.7, 0.9, 0};
  // Written as TOML tables (numbers as JSON writes them) and read again.
  auto table = [](const char* name, const nlohmann::json& j) {
    std::string s = std::string("[") + name + "]\n";
    for (const auto& [k, v] : j.items()) s += k + " = " + v.dump() + "\n";
    return s;
  };
  auto c = parsed(table("consolidation", consolidation_json(cd)) + table("shear", shear_json(sd)));
  auto cr = read_consolidation(c, "consolidation", triaxial::ConsolidationDef{});
  ASSERT_TRUE(cr) << cr.error().message;
  auto sr = read_shear(c, "shear", triaxial::ShearDef{});
  ASSERT_TRUE(sr) << sr.error().message;
  EXPECT_TRUE(c.check_unknown());  // every written key is a key the reader knows
  EXPECT_EQ(consolidation_json(*cr), consolidation_json(cd));
  EXPECT_EQ(shear_json(*sr), shear_json(sd));
  EXPECT_DOUBLE_EQ(sr->inertial_number, 2e-4);
  EXPECT_DOUBLE_EQ(sr->strain_rate, 0.0);
}

TEST(Stages, RenamedAndBadKeysNameTheLine) {
  struct Case {
    std::string text, table, what;
  };
  const Case cases[] = {
      {"[consolidation]\nrelaxation = 0.3\n", "consolidation", "s.toml:2: consolidation.relaxation is now consolidation.servo_relaxation"},
      {"[consolidation]\nmax_wall_speed = 0.3\n", "consolidation", "consolidation.servo_max_wall_speed_m_per_s"},
      {"[consolidation]\nintegral_steps = 10\n", "consolidation", "consolidation.servo_integral_steps"},
      {"[tests.a]\nservo_max_wall_speed = 1\n", "tests.a", "tests.a.servo_max_wall_speed is now tests.a.servo_max_wall_speed_m_per_s"},
      {"[consolidation]\nstress_tolerance = 1.5\n", "consolidation", "consolidation.stress_tolerance"},
      {"[shear]\np0_kPa = 4e8\n", "shear", "shear.p0_kPa"},  // Pa given as kPa
      {"[shear]\nstrain_rate_per_s = 1\ninertial_number = 1e-4\n", "shear", "not both"},
      {"[shear]\nservo_relaxation = 0\n", "shear", "shear.servo_relaxation"},
  };
  for (const Case& k : cases) {
    auto c = parsed(k.text);
    std::string msg = "(accepted)";
    if (k.table == "consolidation") {
      if (auto r = read_consolidation(c, k.table, triaxial::ConsolidationDef{}); !r) msg = r.error().message;
    } else if (auto r = read_shear(c, k.table, triaxial::ShearDef{}); !r) {
      msg = r.error().message;
    }
    EXPECT_TRUE(contains(msg, k.what)) << k.text << " -> " << msg;
  }
}

}  // namespace
}  // namespace grainlab::schema
