// The study file: the built-in default is the paper's Table 2, overrides apply, unknown keys and
// missing references are errors naming file, line and key; a tiny study runs end to end and a
// second invocation does not recompute it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "config/config.hpp"
#include "study/study.hpp"

namespace grainlab::study {
namespace {
namespace fs = std::filesystem;

Expected<StudyDef> parse_text(const std::string& text, const std::vector<std::string>& sets = {}) {
  auto c = config::Config::parse(text, "s.toml");
  if (!c) return c.error();
  if (auto r = c->apply_overrides(sets); !r) return r.error();
  return parse_study(*c);
}

TEST(DefaultStudy, IsThePapersTable2) {
  for (Fidelity f : {Fidelity::Quick, Fidelity::Paper}) {
    auto d = parse_text(default_study_toml(f));
    ASSERT_TRUE(d) << d.error().message;
    ASSERT_EQ(d->tests.size(), 5u);
    const double cu[] = {1.1, 1.1, 1.4, 2.5, 5.0};
    const double e0[] = {0.691, 0.660, 0.635, 0.539, 0.443};
    const std::size_t n_paper[] = {2429, 2429, 10364, 18122, 16417};
    for (int k = 0; k < 5; ++k) {
      const TestSpec& t = d->tests[k];
      EXPECT_EQ(t.index, k + 1);
      EXPECT_DOUBLE_EQ(t.specimen.grading.cu, cu[k]);
      EXPECT_DOUBLE_EQ(t.specimen.target_e0, e0[k]);
      EXPECT_EQ(t.shear.drainage, k == 0 ? triaxial::Drainage::Drained : triaxial::Drainage::Undrained);
      EXPECT_DOUBLE_EQ(t.shear.p0, 400e3);
      EXPECT_DOUBLE_EQ(t.shear.final_strain, 0.20);
      EXPECT_DOUBLE_EQ(t.specimen.grading.d50_m, 0.9e-3);
      const auto& law = std::get<dem::LinearSpringCoulomb>(t.specimen.world.particle_law);
      EXPECT_DOUBLE_EQ(law.k_n, 3.0e7);
      EXPECT_DOUBLE_EQ(law.k_s, 1.0e7);
      EXPECT_DOUBLE_EQ(law.mu, 0.453);
      EXPECT_DOUBLE_EQ(t.specimen.world.local_damping, 0.628);
      if (f == Fidelity::Paper) {
        EXPECT_EQ(t.specimen.spheres, n_paper[k]);
        EXPECT_DOUBLE_EQ(t.specimen.mass_scaling_d_m, 0.0);  // the paper's runs: no scaling
      } else {
        EXPECT_LT(t.specimen.spheres, n_paper[k]);
      }
    }
  }
}

TEST(StudyFile, OverridesApply) {
  auto d = parse_text(default_study_toml(Fidelity::Quick),
                      {"shear.strain_rate_per_s=0.5", "tests.test3.final_strain=0.1", "specimens.s5.spheres=123"});
  ASSERT_TRUE(d) << d.error().message;
  for (const auto& t : d->tests) EXPECT_DOUBLE_EQ(t.shear.strain_rate, 0.5);
  EXPECT_DOUBLE_EQ(d->tests[2].shear.final_strain, 0.1);
  EXPECT_DOUBLE_EQ(d->tests[1].shear.final_strain, 0.2);
  EXPECT_EQ(d->tests[4].specimen.spheres, 123u);
}

TEST(StudyFile, ErrorsNameFileLineAndKey) {
  const std::string base = default_study_toml(Fidelity::Quick);
  auto bad = parse_text(base + "\n[tests.test9]\nindex = 9\nspecimen = \"s1\"\nloading = \"CIUC\"\nstrain_rat = 1\n");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("tests.test9.strain_rat"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("s.toml:"), std::string::npos) << bad.error().message;
  auto missing = parse_text(base + "\n[tests.x]\nspecimen = \"nope\"\nloading = \"CIUC\"\n");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("specimens.nope"), std::string::npos) << missing.error().message;
  auto both = parse_text(base, {"tests.test1.inertial_number=1e-4", "tests.test1.strain_rate_per_s=1"});
  ASSERT_FALSE(both);
  auto loading = parse_text(base, {"tests.test2.loading=CIXX"});
  ASSERT_FALSE(loading);
  EXPECT_NE(loading.error().message.find("tests.test2.loading"), std::string::npos) << loading.error().message;
}

TEST(Study, TinyStudyRunsAndIsNotRecomputed) {
  const fs::path dir = fs::temp_directory_path() / ("grainlab-study-test-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string text = R"(
[study]
name = "tiny"
jobs = 2
[materials.glass]
mu = 0.453
[gradings.g]
cu = 1.5
[specimens.a]
grading = "g"
material = "glass"
spheres = 150
[consolidation]
unbalanced_tolerance = 0.05
[shear]
strain_rate_per_s = 10.0
final_strain = 0.004
output_interval = 0.001
[outputs]
snapshots = [0.0]
[tests.drained]
specimen = "a"
loading = "CIDC"
[tests.undrained]
specimen = "a"
loading = "CIUC"
)";
  auto d = parse_text(text);
  ASSERT_TRUE(d) << (d ? "" : d.error().message);
  auto r = run_study(*d, dir, {});
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_EQ(r->runs.size(), 2u);
  for (const auto& run : r->runs) EXPECT_EQ(run.status, RunOutcome::Status::Finished);
  EXPECT_TRUE(fs::exists(dir / "study_table.txt"));
  EXPECT_TRUE(fs::exists(dir / "config.resolved.toml"));
  EXPECT_TRUE(fs::exists(dir / "drained" / "history.csv"));
  EXPECT_NE(r->table.find("undrained"), std::string::npos);
  EXPECT_NE(r->table.find("fit q_s: not possible"), std::string::npos);  // one undrained test only
  auto again = run_study(*d, dir, {});
  ASSERT_TRUE(again);
  for (const auto& run : again->runs) EXPECT_EQ(run.status, RunOutcome::Status::AlreadyDone);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace grainlab::study
