// A study's [sweep]: one template test expanded into the product of the values, each value read
// and checked by the study's readers in its own copy of the tables it changes, errors naming the
// [sweep] line; the template itself is not run.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "config/config.hpp"
#include "study/study.hpp"
#include "support/laws.hpp"

namespace grainlab::study {
namespace {

const char* base = R"([study]
name = "sw"
[materials.glass]
mu = 0.453
[gradings.g]
cu = 1.1
d50_mm = 0.9
[specimens.s]
grading = "g"
material = "glass"
spheres = 300
relative_density = 0.42
[shear]
p0_kPa = 400.0
final_strain = 0.05
[tests.t]
specimen = "s"
loading = "CIUC"
)";  // 18 lines: [sweep] is line 19, template line 20

Expected<StudyDef> parse(const std::string& sweep) {
  auto c = config::Config::parse(std::string(base) + sweep, "s.toml");
  if (!c) return c.error();
  return parse_study(*c);
}

const TestSpec* find(const StudyDef& d, const std::string& name) {
  const auto it = std::find_if(d.tests.begin(), d.tests.end(), [&](const TestSpec& t) { return t.name == name; });
  return it == d.tests.end() ? nullptr : &*it;
}

TEST(Sweep, ExpandsTheProductIntoNamedTestsWithTheirOwnTables) {
  auto d = parse("[sweep]\ntemplate = \"t\"\ncu = [1.1, 2.5]\nrelative_density = [0.3, 0.6]\nloading = [\"CIDC\", \"CIUC\"]\n"
                 "test.p0_kPa = [100, 400]\nmaterial.mu = [0.3]\n");
  ASSERT_TRUE(d) << d.error().message;
  ASSERT_EQ(d->tests.size(), 16u);  // 2 × 2 × 2 × 2 × 1; the template is not run
  EXPECT_EQ(find(*d, "t"), nullptr);
  EXPECT_EQ(d->sweep_keys, (std::vector<std::string>{"cu", "relative_density", "loading", "test.p0_kPa", "material.mu"}));
  const TestSpec* t = find(*d, "t-cu2_5-relative_density0_3-CIDC-p0_kPa100-mu0_3");
  ASSERT_NE(t, nullptr);
  EXPECT_DOUBLE_EQ(t->specimen.grading.cu, 2.5);
  EXPECT_EQ(t->specimen.state.kind, StateKind::RelativeDensity);
  EXPECT_DOUBLE_EQ(t->specimen.state.value, 0.3);
  EXPECT_EQ(t->shear.drainage, triaxial::Drainage::Drained);
  EXPECT_DOUBLE_EQ(t->shear.p0, 100e3);
  EXPECT_DOUBLE_EQ(t->consolidation.p0, 100e3);
  EXPECT_DOUBLE_EQ(test::law_number(t->specimen.world.particle_law, "mu"), 0.3);
  EXPECT_EQ(t->specimen.spheres, 300u);  // what is not swept is the template's
  ASSERT_EQ(t->origin.sweep.size(), 5u);
  EXPECT_EQ(t->origin.sweep[2].text, "CIDC");
  EXPECT_FALSE(t->origin.sweep[2].is_number);
  EXPECT_DOUBLE_EQ(t->origin.sweep[0].number, 2.5);
  // Its own tables, so that its request.json (what a folder must match) holds its values.
  EXPECT_EQ(t->origin.specimen, t->name);
  EXPECT_EQ(t->origin.grading, t->name);
  EXPECT_EQ(t->request["grading"]["cu"], 2.5);
  // Another combination keeps its own values.
  const TestSpec* u = find(*d, "t-cu1_1-relative_density0_6-CIUC-p0_kPa400-mu0_3");
  ASSERT_NE(u, nullptr);
  EXPECT_DOUBLE_EQ(u->specimen.grading.cu, 1.1);
  EXPECT_DOUBLE_EQ(u->specimen.state.value, 0.6);
  EXPECT_DOUBLE_EQ(u->shear.p0, 400e3);
}

// Another test of the template's specimen still finds it (the copies do not take it away), and
// a template table no test uses any more is not reported as unused.
TEST(Sweep, OtherTestsKeepTheTemplatesTables) {
  auto d = parse("[tests.other]\nspecimen = \"s\"\nloading = \"CIDC\"\n[sweep]\ntemplate = \"t\"\ncu = [1.4, 2.5]\n");
  ASSERT_TRUE(d) << d.error().message;
  ASSERT_EQ(d->tests.size(), 3u);
  const TestSpec* o = find(*d, "other");
  ASSERT_NE(o, nullptr);
  EXPECT_EQ(o->origin.specimen, "s");
  EXPECT_DOUBLE_EQ(o->specimen.grading.cu, 1.1);
  auto alone = parse("[sweep]\ntemplate = \"t\"\ncu = [1.4, 2.5]\n");
  ASSERT_TRUE(alone) << alone.error().message;
  EXPECT_TRUE(alone->notes.empty()) << alone->notes.front();
}

TEST(Sweep, OnlyTestKeysShareTheTemplatesSpecimen) {
  auto d = parse("[sweep]\ntemplate = \"t\"\nloading = [\"CIDC\", \"CIUC\"]\n");
  ASSERT_TRUE(d) << d.error().message;
  ASSERT_EQ(d->tests.size(), 2u);
  for (const TestSpec& t : d->tests) EXPECT_EQ(t.origin.specimen, "s") << t.name;
}

TEST(Sweep, BadSweepsNameTheSweepLine) {
  auto expect_error = [](const std::string& sweep, const std::vector<std::string>& parts) {
    auto d = parse(sweep);
    ASSERT_FALSE(d) << sweep;
    for (const auto& p : parts) EXPECT_NE(d.error().message.find(p), std::string::npos) << p << " not in: " << d.error().message;
  };
  // A value out of range: the study's reader refuses it, naming the [sweep] line (line 21).
  expect_error("[sweep]\ntemplate = \"t\"\nrelative_density = [0.4, 1.5]\n",
               {"s.toml:21", "relative_density = 1.5", "expected a number in [0, 1]"});
  expect_error("[sweep]\ntemplate = \"t\"\nloading = [\"CIUC\", \"CIXC\"]\n", {"s.toml:21", "CIXC"});
  // A key the template leaves to a default or to [shear]: name its table.
  expect_error("[sweep]\ntemplate = \"t\"\np0_kPa = [100]\n", {"s.toml:21", "sets 'p0_kPa' in none", "test.p0_kPa"});
  expect_error("[sweep]\ntemplate = \"t\"\nfoo.cu = [1.1]\n", {"s.toml:21", "test., specimen., grading., material."});
  expect_error("[sweep]\ntemplate = \"t\"\ncu = 1.1\n", {"s.toml:21", "sweep.cu", "non-empty array"});
  expect_error("[sweep]\ntemplate = \"t\"\ncu = [1.1, 1.1]\n", {"s.toml:21", "given twice"});
  expect_error("[sweep]\ntemplate = \"nope\"\ncu = [1.1]\n", {"s.toml:20", "no [tests.nope]"});
  expect_error("[sweep]\ncu = [1.1]\n", {"needs template ="});
  expect_error("[sweep]\ntemplate = \"t\"\n", {"names no key to vary"});
  // A misspelt key lands in the copies and is reported as unknown, at the sweep line.
  expect_error("[sweep]\ntemplate = \"t\"\ntest.p0_kpa = [100]\n", {"s.toml:21", "unknown key 'tests.t-p0_kpa100.p0_kpa'"});
}

}  // namespace
}  // namespace grainlab::study
