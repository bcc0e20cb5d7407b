#include "schema/material.hpp"

#include <gtest/gtest.h>

#include <string>

#include "support/laws.hpp"

namespace grainlab::schema {
namespace {

config::Config parsed(const std::string& text) {
  auto c = config::Config::parse(text, "m.toml");
  EXPECT_TRUE(c) << (c ? "" : c.error().message);
  return std::move(c).value();
}

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

TEST(Material, DefaultsAreTheStudysGlassBalls) {
  // The study's Table 1: ρ = 2500 kg/m³, k_n = 3e7, k_s = 1e7 N/m, μ = 0.453, frictionless
  // walls, local damping 0.628.
  auto c = parsed("[materials.glass]\n");
  auto m = read_material(c, "materials.glass");
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->density_kg_per_m3, 2500.0);
  const auto& l = m->particle_law;
  EXPECT_EQ(dem::contact_law_name(l), "linear");
  EXPECT_EQ(test::law_number(l, "kn_N_per_m"), 3.0e7);
  EXPECT_EQ(test::law_number(l, "ks_N_per_m"), 1.0e7);
  EXPECT_EQ(test::law_number(l, "mu"), 0.453);
  EXPECT_EQ(test::law_number(l, "damping_normal"), 0.0);
  EXPECT_EQ(m->mu_wall, 0.0);
  EXPECT_EQ(m->damping, 0.628);
  EXPECT_EQ(m->overlap_at_force(3.0e7, 1e-3), 1.0);  // linear: δ = F/k_n
  // The resolved config records the stiffnesses and friction, not the optional law terms.
  const std::string resolved = c.resolved_toml();
  EXPECT_TRUE(contains(resolved, "kn_N_per_m")) << resolved;
  EXPECT_FALSE(contains(resolved, "damping_normal")) << resolved;
  EXPECT_FALSE(contains(resolved, "law = ")) << resolved;
}

TEST(Material, ReadsEveryKeyAndTheWallLawIsTheSphereLawWithItsFriction) {
  auto c = parsed(R"([material]
density_kg_per_m3 = 2650
law = "linear"
kn_N_per_m = 5e7
ks_N_per_m = 2e7
mu = 0.5
damping_normal = 0.1
dashpot_mode = "no_tension"
mu_wall = 0.2
damping = 0.7
density_scale = 10
time_step_safety = 0.4
)");
  auto m = read_material(c, "material");
  ASSERT_TRUE(m) << m.error().message;
  ASSERT_TRUE(c.check_unknown()) << c.check_unknown().error().message;
  const auto& l = m->particle_law;
  EXPECT_EQ(test::law_number(l, "kn_N_per_m"), 5e7);
  EXPECT_EQ(test::law_number(l, "ks_N_per_m"), 2e7);
  EXPECT_EQ(test::law_number(l, "mu"), 0.5);
  EXPECT_EQ(test::law_number(l, "damping_normal"), 0.1);
  EXPECT_EQ(test::law_text(l, "dashpot_mode"), "no_tension");
  const auto w = m->wall_law();
  EXPECT_EQ(test::law_number(w, "kn_N_per_m"), 5e7);
  EXPECT_EQ(test::law_number(w, "mu"), 0.2);
  dem::WorldDef wd;
  apply_material(*m, wd);
  EXPECT_EQ(wd.local_damping, 0.7);
  EXPECT_EQ(wd.density_scale, 10.0);
  EXPECT_EQ(wd.time_step_safety, 0.4);
  EXPECT_EQ(dem::friction(wd.wall_law), 0.2);
  // The writer uses the reader's keys: written back as a table, it reads the same material.
  const auto j = material_json(*m);
  std::string toml = "[material]\n";
  for (const auto& [k, v] : j.items()) toml += k + " = " + v.dump() + "\n";
  auto c2 = parsed(toml);
  auto m2 = read_material(c2, "material");
  ASSERT_TRUE(m2) << m2.error().message;
  EXPECT_TRUE(c2.check_unknown());
  EXPECT_EQ(material_json(*m2), j);
}

TEST(Material, BadValuesNameTheFileLineKeyAndRange) {
  struct Case {
    const char* text;
    const char* expect;
  } cases[] = {
      {"[material]\nkn_N_per_m = 3e13\n", "m.toml:2: material.kn_N_per_m"},
      {"[material]\nkn_N_per_m = -1\n", "in (0, 1000000000000]"},
      {"[material]\nmu = -0.1\n", "material.mu"},
      {"[material]\ndamping = 1.0\n", "material.damping"},
      {"[material]\ndamping_normal = 1.5\n", "material.damping_normal"},
      {"[material]\ndashpot_mode = \"half\"\n", "m.toml:2: material.dashpot_mode: expected one of"},
      {"[material]\nlaw = \"hertz\"\n", "material.law"},
      {"[material]\ndensity_kg_per_m3 = 0\n", "material.density_kg_per_m3"},
  };
  for (const Case& k : cases) {
    auto c = parsed(k.text);
    auto m = read_material(c, "material");
    ASSERT_FALSE(m) << k.text;
    EXPECT_TRUE(contains(m.error().message, k.expect)) << k.text << " → " << m.error().message;
  }
}

TEST(Material, RenamedKeysAreRefusedNamingTheNewKey) {
  auto c = parsed("[contact]\nk_n_N_per_m = 3e7\nwall_mu = 0.1\n");
  auto r = check_renamed(c, {{"contact.k_n_N_per_m", "material.kn_N_per_m"}, {"contact.wall_mu", "material.mu_wall"},
                             {"numerics.local_damping", "material.damping"}});
  ASSERT_FALSE(r);
  EXPECT_TRUE(contains(r.error().message, "m.toml:2: contact.k_n_N_per_m is now material.kn_N_per_m"))
      << r.error().message;
  EXPECT_TRUE(contains(r.error().message, "m.toml:3: contact.wall_mu is now material.mu_wall")) << r.error().message;
  EXPECT_FALSE(contains(r.error().message, "local_damping")) << r.error().message;
  EXPECT_TRUE(check_renamed(parsed("[material]\nmu = 0.3\n"), {{"contact.mu", "material.mu"}}));
}

}  // namespace
}  // namespace grainlab::schema
