// The study file: the built-in default is the paper's Table 2, overrides apply, unknown keys and
// missing references are errors naming file, line and key; a tiny study runs end to end and a
// second invocation does not recompute it.
#include <algorithm>
#include <sstream>
#include <cmath>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "config/config.hpp"
#include "packing/specimen.hpp"
#include "analysis/results_json.hpp"
#include "study/study.hpp"
#include "support/laws.hpp"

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
  // Both built-in studies hold Table 2's tests (Cu, loading, p0', material, sizes); the default
  // prepares every specimen at D_r = 0.42 against its own index void ratios, 'table2-e0' at the
  // literal e0 of Table 2.
  for (Builtin b : {Builtin::Table2, Builtin::Table2LiteralE0})
    for (Fidelity f : {Fidelity::Quick, Fidelity::Paper}) {
      auto d = parse_text(default_study_toml(f, b));
      ASSERT_TRUE(d) << d.error().message;
      ASSERT_EQ(d->tests.size(), 5u);
      EXPECT_EQ(d->index.compute, b == Builtin::Table2);
      const double cu[] = {1.1, 1.1, 1.4, 2.5, 5.0};
      const double e0[] = {0.691, 0.660, 0.635, 0.539, 0.443};
      const std::size_t n_paper[] = {2429, 2429, 10364, 18122, 16417};
      const double box_mm[] = {12, 12, 20, 16, 10};
      for (int k = 0; k < 5; ++k) {
        const TestSpec& t = d->tests[k];
        EXPECT_EQ(t.index, k + 1);
        EXPECT_NEAR(t.specimen.grading.cu, cu[k], 1e-3);  // Cu = 5: the tabulated DEM curve, 4.9992
        if (b == Builtin::Table2) {
          EXPECT_EQ(t.specimen.state.kind, StateKind::RelativeDensity);
          EXPECT_DOUBLE_EQ(t.specimen.state.value, 0.42);
          EXPECT_EQ(t.specimen.method, SpecimenSpec::Method::Prepared);
          EXPECT_EQ(t.specimen.prep_method, packing::PrepMethod::FrictionAdjusted);
        } else {
          EXPECT_EQ(t.specimen.state.kind, StateKind::VoidRatio);
          EXPECT_DOUBLE_EQ(t.specimen.target_e0, e0[k]);
        }
        EXPECT_EQ(t.shear.drainage, k == 0 ? triaxial::Drainage::Drained : triaxial::Drainage::Undrained);
        EXPECT_DOUBLE_EQ(t.shear.p0, 400e3);
        EXPECT_DOUBLE_EQ(t.shear.final_strain, 0.20);
        // Quick: 2 /s undrained, 1 /s drained (2 /s failed the seed-means check, docs/triaxial.md
        // §6f); paper: 0.5 /s.
        EXPECT_DOUBLE_EQ(t.shear.strain_rate, f == Fidelity::Paper ? 0.5 : k == 0 ? 1.0 : 2.0);
        EXPECT_NEAR(t.specimen.grading.d50_m, 0.9e-3, 1e-12);
        EXPECT_EQ(t.specimen.curve.has_value(), k == 4);
        const auto& law = t.specimen.world.particle_law;
        EXPECT_EQ(dem::contact_law_name(law), "linear");
        EXPECT_DOUBLE_EQ(test::law_number(law, "kn_N_per_m"), 3.0e7);
        EXPECT_DOUBLE_EQ(test::law_number(law, "ks_N_per_m"), 1.0e7);
        EXPECT_DOUBLE_EQ(test::law_number(law, "mu"), 0.453);
        EXPECT_DOUBLE_EQ(t.specimen.world.local_damping, 0.628);
        if (f == Fidelity::Paper) {
          EXPECT_EQ(t.specimen.spheres, n_paper[k]);
          EXPECT_DOUBLE_EQ(t.specimen.mass_scaling_d_m, 0.0);  // the paper's runs: no scaling
          // Prepared in Table 2's box by the friction-adjusted method.
          EXPECT_EQ(t.specimen.method, SpecimenSpec::Method::Prepared);
          EXPECT_EQ(t.specimen.prep_method, packing::PrepMethod::FrictionAdjusted);
          EXPECT_DOUBLE_EQ(t.specimen.box_length, box_mm[k] * 1e-3);
        } else {
          EXPECT_LT(t.specimen.spheres, n_paper[k]);
          if (b == Builtin::Table2LiteralE0) {
            EXPECT_EQ(t.specimen.method, SpecimenSpec::Method::Growth);
          }
        }
      }
      // Tests 1 and 2 ask for the same state of the same grading: one specimen definition.
      if (b == Builtin::Table2) {
        EXPECT_EQ(d->tests[0].origin.specimen, d->tests[1].origin.specimen);
      }
    }
}

TEST(StudyFile, OverridesApply) {
  auto d = parse_text(default_study_toml(Fidelity::Quick),
                      {"shear.strain_rate_per_s=0.5", "tests.test3.final_strain=0.1", "specimens.s5.spheres=123"});
  ASSERT_TRUE(d) << d.error().message;
  // [shear] reaches every test that does not set the key itself; the quick test 1 (drained)
  // sets its own 1 /s, which its own key overrides.
  EXPECT_DOUBLE_EQ(d->tests[0].shear.strain_rate, 1.0);
  for (std::size_t k = 1; k < d->tests.size(); ++k) EXPECT_DOUBLE_EQ(d->tests[k].shear.strain_rate, 0.5);
  auto own = parse_text(default_study_toml(Fidelity::Quick), {"tests.test1.strain_rate_per_s=0.5"});
  ASSERT_TRUE(own) << own.error().message;
  EXPECT_DOUBLE_EQ(own->tests[0].shear.strain_rate, 0.5);
  EXPECT_DOUBLE_EQ(d->tests[2].shear.final_strain, 0.1);
  EXPECT_DOUBLE_EQ(d->tests[1].shear.final_strain, 0.2);
  EXPECT_EQ(d->tests[4].specimen.spheres, 123u);
}

// [index] mass_scaling_d_mm: 0 (true masses) unless set; a negative one names the key.
TEST(StudyFile, IndexMassScalingIsOffUnlessSet) {
  auto d = parse_text(default_study_toml(Fidelity::Quick));
  ASSERT_TRUE(d) << d.error().message;
  EXPECT_EQ(d->index.mass_scaling_d_m, 0.0);
  EXPECT_GT(d->tests[3].specimen.mass_scaling_d_m, 0.0);  // test 4's own fines are scaled
  auto set = parse_text(default_study_toml(Fidelity::Quick), {"index.mass_scaling_d_mm=0.5"});
  ASSERT_TRUE(set) << set.error().message;
  EXPECT_DOUBLE_EQ(set->index.mass_scaling_d_m, 0.5e-3);
  auto bad = parse_text(default_study_toml(Fidelity::Quick), {"index.mass_scaling_d_mm=-1"});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("index.mass_scaling_d_mm"), std::string::npos) << bad.error().message;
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

TEST(StudyFile, TablesNoTestUsesAreSkippedWithANoteNamingThem) {
  // A study cut to one test keeps the gradings, materials and specimens of the others: they are
  // not unknown keys, but the runner says that they were skipped, with their line.
  const std::string text = R"([materials.glass]
mu = 0.453
[materials.steel]
mu = 0.2
[gradings.a]
cu = 1.1
[gradings.b]
cu = 2.5
[specimens.s1]
grading = "a"
material = "glass"
spheres = 300
[specimens.s2]
grading = "b"
material = "steel"
[tests.t1]
specimen = "s1"
loading = "CIDC"
)";
  auto d = parse_text(text);
  ASSERT_TRUE(d) << d.error().message;
  ASSERT_EQ(d->tests.size(), 1u);
  ASSERT_EQ(d->notes.size(), 3u);
  EXPECT_EQ(d->notes[0], "s.toml:13: [specimens.s2] is used by no test; skipped");
  EXPECT_EQ(d->notes[1], "s.toml:7: [gradings.b] is used by no test; skipped");
  EXPECT_EQ(d->notes[2], "s.toml:3: [materials.steel] is used by no test; skipped");
  // A misspelt key in a table that is used is still an error, and the default has no notes.
  auto typo = parse_text(text, {"gradings.a.cuu=1.2"});
  ASSERT_FALSE(typo);
  EXPECT_NE(typo.error().message.find("unknown key 'gradings.a.cuu'"), std::string::npos) << typo.error().message;
  auto def = parse_text(default_study_toml(Fidelity::Paper));
  ASSERT_TRUE(def) << def.error().message;
  EXPECT_TRUE(def->notes.empty());
}

TEST(StudyFile, SpecimenFilesAreRelativeToTheStudyFileAndMustExist) {
  // checkpoint = / packing = are found beside the study file, as grading files are, and a path
  // that does not lead to a file stops the study at once, naming the line and key.
  const fs::path dir = fs::temp_directory_path() / ("grainlab_study_paths_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "spec.ckpt") << "placeholder";
  const std::string text =
      "[materials.glass]\nmu = 0.453\n[specimens.s1]\nmaterial = \"glass\"\ncheckpoint = \"spec.ckpt\"\n"
      "[tests.t1]\nspecimen = \"s1\"\nloading = \"CIUC\"\n";
  auto c = config::Config::parse(text, (dir / "study.toml").string());
  ASSERT_TRUE(c) << c.error().message;
  auto d = parse_study(*c);
  ASSERT_TRUE(d) << d.error().message;
  EXPECT_EQ(d->tests[0].specimen.source, SpecimenSource::Checkpoint);
  EXPECT_EQ(d->tests[0].specimen.path, dir / "spec.ckpt");
  auto missing = parse_text(text, {"specimens.s1.checkpoint=\"nope.ckpt\""});
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("--set specimens.s1.checkpoint=\"nope.ckpt\": specimens.s1.checkpoint: cannot read 'nope.ckpt'"),
            std::string::npos)
      << missing.error().message;
  auto packing = parse_text("[materials.glass]\nmu = 0.453\n[specimens.s1]\nmaterial = \"glass\"\npacking = \"none.txt\"\n"
                            "[tests.t1]\nspecimen = \"s1\"\nloading = \"CIUC\"\n");
  ASSERT_FALSE(packing);
  EXPECT_NE(packing.error().message.find("s.toml:5: specimens.s1.packing: cannot read 'none.txt' (expected a text packing"),
            std::string::npos)
      << packing.error().message;
  fs::remove_all(dir);
}

TEST(StudyFile, SpecimenMethodsAndTabulatedGradings) {
  const std::string base = default_study_toml(Fidelity::Quick, Builtin::Table2LiteralE0);
  // A specimen with e0 is prepared to it (friction-adjusted unless told otherwise).
  auto d = parse_text(base, {"specimens.s1.method=friction", "specimens.s1.box_mm=12", "specimens.s2.method=study"});
  ASSERT_TRUE(d) << d.error().message;
  EXPECT_EQ(d->tests[0].specimen.method, SpecimenSpec::Method::Prepared);
  EXPECT_EQ(d->tests[0].specimen.prep_method, packing::PrepMethod::FrictionAdjusted);
  EXPECT_DOUBLE_EQ(d->tests[0].specimen.box_length, 12e-3);
  EXPECT_EQ(d->tests[1].specimen.prep_method, packing::PrepMethod::Study);
  // A preparation to a target needs the target.
  auto no_e0 = parse_text(base + "\n[specimens.t]\ngrading = \"cu1_1\"\nmaterial = \"glass\"\nmethod = \"friction\"\n"
                                 "[tests.t]\nspecimen = \"t\"\nloading = \"CIUC\"\n");
  ASSERT_FALSE(no_e0);
  EXPECT_NE(no_e0.error().message.find("needs e0"), std::string::npos) << no_e0.error().message;
  // Points: the curve's own d50 and Cu; lists of different lengths are an error naming the key.
  const TestSpec& t5 = d->tests[4];
  ASSERT_TRUE(t5.specimen.curve.has_value());
  EXPECT_NEAR(t5.specimen.curve->characteristics().d60 / t5.specimen.curve->characteristics().d10, 1.2418 / 0.2484, 1e-9);
  auto uneven = parse_text(base, {"gradings.cu5.passing_percent=[0, 50, 100]"});
  ASSERT_FALSE(uneven);
  EXPECT_NE(uneven.error().message.find("gradings.cu5.d_mm"), std::string::npos) << uneven.error().message;
  auto decreasing = parse_text(base, {"gradings.cu5.passing_percent=[0, 10, 30, 50, 40, 100]"});
  ASSERT_FALSE(decreasing);
  // Family keys beside a table are unknown keys.
  auto mixed = parse_text(base, {"gradings.cu5.cu=5"});
  ASSERT_FALSE(mixed);
  EXPECT_NE(mixed.error().message.find("gradings.cu5.cu"), std::string::npos) << mixed.error().message;
}

// The runner's prepared specimens go through packing::prepare_specimen: its facts are the
// specimen's "preparation" record, and a target the method cannot reach stops the test with the
// method's note instead of shearing another specimen.
TEST(Study, PreparedSpecimenCarriesItsPreparationFactsAndUnreachableTargetsStop) {
  SpecimenSpec s;
  s.method = SpecimenSpec::Method::Prepared;
  s.grading.cu = 1.5;
  s.grading.d50_m = 0.9e-3;
  s.spheres = 80;
  s.seed = 3;
  s.target_e0 = 0.9;
  s.e_tolerance = 0.5;  // plumbing, not accuracy (the packing tests hold ±0.003)
  s.world.particle_law = test::linear_law(3e7, 1e7, 0.453);
  s.world.wall_law = test::linear_law(3e7, 1e7, 0.0);
  s.world.local_damping = 0.628;
  triaxial::ConsolidationDef c;
  auto sp = prepare_specimen(s, c);
  ASSERT_TRUE(sp) << sp.error().message;
  const auto& prep = sp->facts.at("preparation");
  EXPECT_EQ(prep.at("source"), "prepared");
  EXPECT_EQ(prep.at("method"), "friction");
  EXPECT_GE(prep.at("iterations").size(), 1u);
  EXPECT_NEAR(sp->facts.at("e0").get<double>(), prep.at("e0").get<double>(), 0.01);
  EXPECT_TRUE(sp->facts.at("consolidation").at("converged").get<bool>());
  // The rest check ran on a copy after the consolidation: from the consolidated p', over the
  // requested inertial times (packing_test.cpp checks its physics on exact equilibria).
  const auto& rc = sp->facts.at("rest_check");
  EXPECT_EQ(rc.at("inertial_times").get<double>(), c.rest_check_inertial_times);
  EXPECT_GT(rc.at("steps").get<std::uint64_t>(), 0u);
  EXPECT_NEAR(rc.at("p_start_kPa").get<double>(), c.p0 / 1e3, c.p0 / 1e3 * c.stress_tolerance);
  EXPECT_TRUE(std::isfinite(rc.at("relaxation").get<double>()));
  EXPECT_FALSE(sp->facts.contains("relaxation"));  // off by default
  // With the relaxation on, the specimen is held at constant volume with the lower damping,
  // consolidated again, and both steps are reported; the rest check comes after them.
  triaxial::ConsolidationDef cr = c;
  cr.relax_inertial_times = 5;
  cr.relax_damping = 0.2;
  auto relaxed = prepare_specimen(s, cr);
  ASSERT_TRUE(relaxed) << relaxed.error().message;
  const auto& rx = relaxed->facts.at("relaxation");
  EXPECT_EQ(rx.at("inertial_times").get<double>(), 5.0);
  EXPECT_EQ(rx.at("damping").get<double>(), 0.2);
  EXPECT_NEAR(rx.at("p_start_kPa").get<double>(), c.p0 / 1e3, c.p0 / 1e3 * c.stress_tolerance);
  EXPECT_NEAR(rx.at("e_after").get<double>(), relaxed->facts.at("e0").get<double>(), 1e-12);
  EXPECT_TRUE(relaxed->facts.at("reconsolidation").at("converged").get<bool>());
  EXPECT_NEAR(relaxed->facts.at("rest_check").at("p_start_kPa").get<double>(), c.p0 / 1e3,
              c.p0 / 1e3 * c.stress_tolerance);
  EXPECT_DOUBLE_EQ(relaxed->world.def().local_damping, 0.628);  // restored for the shear
  s.target_e0 = 0.30;  // far denser than spheres pack
  s.e_tolerance = 0.003;
  auto none = prepare_specimen(s, c);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("not reached"), std::string::npos) << none.error().message;
  // Tagged, so that a study lists it as a state out of reach rather than a failed run.
  EXPECT_EQ(none.error().message.rfind(state_not_reached_tag, 0), 0u) << none.error().message;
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
  // results.csv: the header and one row per test, from each test's own results.
  auto read = [](const fs::path& p) {
    std::ifstream i(p);
    std::stringstream ss;
    ss << i.rdbuf();
    return ss.str();
  };
  const std::string csv = read(dir / "results.csv");
  std::string expected = analysis::results_csv_header();
  for (const auto& run : r->runs) {
    ASSERT_TRUE(run.summary.results);
    expected += analysis::results_csv_row(*run.summary.results);
  }
  EXPECT_EQ(csv, expected);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);
  auto again = run_study(*d, dir, {});
  ASSERT_TRUE(again);
  for (const auto& run : again->runs) EXPECT_EQ(run.status, RunOutcome::Status::AlreadyDone);
  // The finished tests read back from their summary.json give the same table and results.csv.
  EXPECT_EQ(read(dir / "results.csv"), csv);
  EXPECT_EQ(again->table.substr(0, again->table.find("study wall time")), r->table.substr(0, r->table.find("study wall time")));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace grainlab::study
