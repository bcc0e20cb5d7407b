// The calibration config: a good file parses (lab curves read and resampled, defaults filled);
// bad input is refused before any DEM run with FILE:LINE, the key and what was expected.
#include <gtest/gtest.h>

#include "calibration/calibration.hpp"
#include "config/config.hpp"
#include "support.hpp"

namespace grainlab::calibration {
namespace {
namespace fs = std::filesystem;
using testing::temp_dir;
using testing::write_file;

struct Fixture {
  fs::path dir;
  Fixture() : dir(temp_dir("config")) {
    // Drained lab curve to 3 %, undrained to 1.5 %.
    write_file(dir / "lab_d.csv", testing::synthetic_history(
        0.03, 0.001, [](double e) { return 4e5 * (1 - std::exp(-e / 0.004)); }, [](double e) { return 0.2 * e - 20 * e * e; },
        [](double e) { return 4e5 + 4e5 * (1 - std::exp(-e / 0.004)) / 3; }));
    write_file(dir / "lab_u.csv", testing::synthetic_history(
        0.015, 0.001, [](double e) { return 2e7 * e; }, [](double) { return 0.0; },
        [](double e) { return 4e5 - 2e6 * e; }));
  }
  static std::string base() {
    return "[calibration]\n"                 // 1
           "name = \"t\"\n"                  // 2
           "[drained]\n"                     // 3
           "lab = \"lab_d.csv\"\n"           // 4
           "[undrained]\n"                   // 5
           "lab = \"lab_u.csv\"\n"           // 6
           "[shear]\n"                       // 7
           "strain_rate_per_s = 5.0\n"       // 8
           "[misfit]\n"                      // 9
           "eps_end = 0.01\n"                // 10
           "points = 11\n";                  // 11
  }
  Expected<CalibrationDef> parse(const std::string& text, const std::vector<std::string>& sets = {}) {
    write_file(dir / "calib.toml", text);
    auto c = config::Config::load(dir / "calib.toml");
    if (!c) return c.error();
    if (auto r = c->apply_overrides(sets); !r) return r.error();
    return parse_calibration(*c, dir);
  }
};

void expect_error(const Expected<CalibrationDef>& r, const std::vector<std::string>& parts) {
  ASSERT_FALSE(r) << "expected an error containing " << parts.front();
  for (const auto& p : parts) EXPECT_NE(r.error().message.find(p), std::string::npos) << "'" << p << "' not in: " << r.error().message;
}

TEST(CalibrationConfig, AGoodFileParses) {
  Fixture f;
  auto d = f.parse(Fixture::base() +
                   "[parameters.mu]\nlo = 0.2\nhi = 0.8\n[parameters.kn_N_per_m]\nlo = 1e7\nhi = 1e8\nlog = true\nstart = 3e7\n"
                   "[optimiser]\nalgorithm = \"neldermead\"\nmax_evaluations = 7\n");
  ASSERT_TRUE(d) << d.error().message;
  ASSERT_EQ(d->space.size(), 2u);
  EXPECT_EQ(d->space.params[1].name, "kn_N_per_m");
  EXPECT_TRUE(d->space.params[1].log);
  EXPECT_EQ(d->optimiser.algorithm, Algorithm::NelderMead);
  EXPECT_EQ(d->optimiser.max_evaluations, 7);
  ASSERT_TRUE(d->drained && d->undrained);
  EXPECT_EQ(d->drained->lab.grid.q.size(), 11u);
  EXPECT_EQ(d->drained->spec.shear.drainage, triaxial::Drainage::Drained);
  EXPECT_EQ(d->undrained->spec.shear.drainage, triaxial::Drainage::Undrained);
  // Default final strain: a little past the grid's end; default p0': the lab curve's.
  EXPECT_GE(d->drained->spec.shear.final_strain, 0.01);
  EXPECT_NEAR(d->drained->spec.shear.p0, 4e5, 1e-6);
  EXPECT_NE(d->resolved_toml.find("max_evaluations = 7"), std::string::npos);
  // The fingerprint follows what defines the objective, not the optimiser settings.
  auto d2 = f.parse(Fixture::base() +
                    "[parameters.mu]\nlo = 0.2\nhi = 0.8\n[parameters.kn_N_per_m]\nlo = 1e7\nhi = 1e8\nlog = true\nstart = 3e7\n",
                    {"optimiser.max_evaluations=99"});
  ASSERT_TRUE(d2);
  EXPECT_EQ(d->fingerprint(), d2->fingerprint());
  auto d3 = f.parse(Fixture::base() + "[parameters.mu]\nlo = 0.2\nhi = 0.8\n", {"misfit.weights.undrained_path=2"});
  ASSERT_TRUE(d3);
  EXPECT_NE(d->fingerprint(), d3->fingerprint());
}

TEST(CalibrationConfig, InvertedBounds) {
  Fixture f;
  expect_error(f.parse(Fixture::base() + "[parameters.mu]\nlo = 0.8\nhi = 0.2\n"),
               {"calib.toml:14", "parameters.mu", "expected lo < hi", "lo = 0.8"});
}

TEST(CalibrationConfig, UnknownParameter) {
  Fixture f;
  expect_error(f.parse(Fixture::base() + "[parameters.phi]\nlo = 0.2\nhi = 0.8\n"),
               {"calib.toml:", "parameters.phi", "unknown parameter 'phi'",
                "kn_N_per_m, ks_N_per_m, mu, damping_normal, damping_shear", "law 'linear'"});
}

// The fitted parameters are the law's registry keys: the names of before are refused with the
// new name, any numeric key of the law can be fitted, and its bounds must lie in the key's range.
TEST(CalibrationConfig, ParametersAreTheLawsKeysWithTheirRanges) {
  Fixture f;
  expect_error(f.parse(Fixture::base() + "[parameters.k_n]\nlo = 1e7\nhi = 1e8\n"),
               {"calib.toml:", "parameters.k_n", "parameter 'k_n' is now 'kn_N_per_m'"});
  expect_error(f.parse(Fixture::base() + "[parameters.k_s]\nlo = 1e6\nhi = 1e8\n"), {"'k_s' is now 'ks_N_per_m'"});
  auto d = f.parse(Fixture::base() + "[parameters.damping_normal]\nlo = 0.05\nhi = 0.5\n");
  ASSERT_TRUE(d) << d.error().message;
  EXPECT_EQ(d->space.params[0].name, "damping_normal");
  expect_error(f.parse(Fixture::base() + "[parameters.damping_normal]\nlo = 0.1\nhi = 1.5\n"),
               {"calib.toml:14", "parameters.damping_normal.hi", "expected a value in [0, 1)", "got 1.5"});
  expect_error(f.parse(Fixture::base() + "[parameters.ks_N_per_m]\nlo = -1e6\nhi = 1e8\n"),
               {"calib.toml:13", "parameters.ks_N_per_m.lo", "expected a value in (0, 1e+12]", "got -1e+06"});
  expect_error(f.parse(Fixture::base() + "[parameters.mu]\nlo = -0.1\nhi = 0.8\n"),
               {"calib.toml:13", "parameters.mu.lo", "expected a value in [0, 1000]"});
}

TEST(CalibrationConfig, LogScaleNeedsPositiveBounds) {
  Fixture f;
  expect_error(f.parse(Fixture::base() + "[parameters.mu]\nlo = 0.0\nhi = 0.8\nlog = true\n"),
               {"calib.toml:13", "log = true needs lo > 0"});
}

TEST(CalibrationConfig, StartOutsideTheBounds) {
  Fixture f;
  expect_error(f.parse(Fixture::base() + "[parameters.mu]\nlo = 0.2\nhi = 0.8\nstart = 0.9\n"),
               {"calib.toml:15", "parameters.mu.start", "[0.2, 0.8]"});
}

TEST(CalibrationConfig, LabCurveShorterThanTheGrid) {
  Fixture f;
  expect_error(f.parse(Fixture::base() + "[parameters.mu]\nlo = 0.2\nhi = 0.8\n", {"misfit.eps_end=0.02"}),
               {"calib.toml:6", "undrained.lab", "lab_u.csv", "reaches eps_a = 0.015", "shorter than the strain grid",
                "0.02"});
}

// The specimens are read by the study's readers: [grading] as a study's [gradings.NAME], [specimen]
// as its [specimens.NAME] recipe, with [drained.specimen] overriding it key by key (a state given
// there replaces the shared one). The keys of before are refused with their new names.
TEST(CalibrationConfig, SpecimensThroughTheSchemaReaders) {
  Fixture f;
  const std::string mu = "[parameters.mu]\nlo = 0.2\nhi = 0.8\n";
  auto d = f.parse(Fixture::base() + mu + "[grading]\ncu = 1.5\nd50_mm = 0.8\n[specimen]\ne0 = 0.70\nseed = 4\n"
                   "[undrained.specimen]\ne0 = 0.75\nspheres = 500\n");
  ASSERT_TRUE(d) << d.error().message;
  const auto& ds = d->drained->spec.specimen;
  const auto& us = d->undrained->spec.specimen;
  EXPECT_DOUBLE_EQ(ds.grading.cu, 1.5);
  EXPECT_DOUBLE_EQ(ds.grading.d50_m, 0.8e-3);
  EXPECT_EQ(ds.spheres, 2429u);  // the recipe's default
  EXPECT_EQ(us.spheres, 500u);
  EXPECT_EQ(ds.seed, 4u);
  EXPECT_EQ(us.seed, 4u);        // inherited
  EXPECT_DOUBLE_EQ(ds.target_e0, 0.70);
  EXPECT_DOUBLE_EQ(us.target_e0, 0.75);
  EXPECT_EQ(ds.method, study::SpecimenSpec::Method::Prepared);  // friction-adjusted with a state
  EXPECT_EQ(ds.prep_method, packing::PrepMethod::FrictionAdjusted);
  // The two definitions differ, so the tests do not share a packing; the record names the keys.
  const auto dem = d->dem_json();
  EXPECT_EQ(dem["drained"]["specimen"]["e0"], 0.70);
  EXPECT_EQ(dem["undrained"]["specimen"]["spheres"], 500);
  EXPECT_EQ(dem["drained"]["specimen"]["grading"]["cu"], 1.5);
  EXPECT_NE(dem["drained"]["specimen"], dem["undrained"]["specimen"]);

  // The method follows the shared table where both have a state; a growth stays a growth.
  auto m = f.parse(Fixture::base() + mu + "[specimen]\ne0 = 0.70\nmethod = \"study\"\n[undrained.specimen]\ne0 = 0.72\n");
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->undrained->spec.specimen.prep_method, packing::PrepMethod::Study);
  auto g = f.parse(Fixture::base() + mu + "[specimen]\nprep_friction = 0.1\n");
  ASSERT_TRUE(g) << g.error().message;
  EXPECT_EQ(g->undrained->spec.specimen.method, study::SpecimenSpec::Method::Growth);
  EXPECT_DOUBLE_EQ(g->undrained->spec.specimen.prep_friction, 0.1);

  // A tabulated grading (points) as in a study.
  auto t = f.parse(Fixture::base() + mu + "[grading]\nd_mm = [0.5, 1.0, 2.0]\npassing_percent = [0, 50, 100]\n");
  ASSERT_TRUE(t) << t.error().message;
  EXPECT_TRUE(t->drained->spec.specimen.curve.has_value());
  EXPECT_NEAR(t->drained->spec.specimen.grading.d50_m, 1.0e-3, 1e-12);

  expect_error(f.parse(Fixture::base() + mu + "[specimen]\ncu = 1.3\n"),
               {"calib.toml:16", "specimen.cu is now grading.cu"});
  expect_error(f.parse(Fixture::base() + mu + "[drained.specimen]\nd50_mm = 0.9\n"),
               {"drained.specimen.d50_mm is now grading.d50_mm"});
  expect_error(f.parse(Fixture::base() + mu + "[specimen]\nrelative_density = 0.42\n"),
               {"calib.toml:16", "specimen.relative_density", "grainlab prepare", "specimen.packing"});
  expect_error(f.parse(Fixture::base() + mu + "[specimen]\nboundary = \"periodic\"\n"),
               {"calib.toml:16", "specimen.boundary", "wall box"});
  expect_error(f.parse(Fixture::base() + mu + "[specimen]\nspheres = -5\n"), {"calib.toml:16", "specimen.spheres"});
  expect_error(f.parse(Fixture::base() + mu + "[specimen]\ne0 = 0.7\nrelative_density = 0.4\n"),
               {"give one of e0, relative_density and state_parameter"});
}

TEST(CalibrationConfig, MissingFiles) {
  Fixture f;
  expect_error(f.parse(Fixture::base() + "[parameters.mu]\nlo = 0.2\nhi = 0.8\n", {"drained.lab=\"nope.csv\""}),
               {"drained.lab", "nope.csv", "cannot read"});
  expect_error(f.parse(Fixture::base() + "[parameters.mu]\nlo = 0.2\nhi = 0.8\n[specimen]\npacking = \"none.txt\"\n"),
               {"calib.toml:16", "specimen.packing", "none.txt"});
  expect_error(f.parse("[calibration]\nname = \"x\"\n[parameters.mu]\nlo = 0.2\nhi = 0.8\n"), {"no lab test"});
}

TEST(CalibrationConfig, UnknownKeysAndWrongTypes) {
  Fixture f;
  expect_error(f.parse(Fixture::base() + "[parameters.mu]\nlo = 0.2\nhi = 0.8\nlgo = true\n"),
               {"calib.toml:15", "unknown key 'parameters.mu.lgo'"});
  expect_error(f.parse(Fixture::base() + "[parameters.mu]\nlo = 0.2\nhi = 0.8\n", {"optimiser.algorithm=simplex"}),
               {"optimiser.algorithm", "bobyqa"});
  expect_error(f.parse(Fixture::base() + "[parameters.mu]\nlo = \"a\"\nhi = 0.8\n"), {"calib.toml:13", "parameters.mu.lo"});
  expect_error(f.parse(Fixture::base() + "[parameters.mu]\nlo = 0.2\n"), {"parameters.mu", "lo and hi"});
  expect_error(f.parse(Fixture::base() + "[parameters.mu]\nlo = 0.2\nhi = 0.8\n", {"misfit.weights.drained_q=-1"}),
               {"misfit.weights.drained_q"});
  expect_error(f.parse(Fixture::base()), {"no parameter to fit"});
  // A drained curve given as the undrained test.
  expect_error(f.parse(Fixture::base() + "[parameters.mu]\nlo = 0.2\nhi = 0.8\n", {"undrained.lab=\"lab_d.csv\""}),
               {"undrained.lab", "expected an undrained (CIUC) test", "CIDC"});
}

TEST(CalibrationConfig, LabCurvesInAnyFormatTheAnalysisReads) {
  // Undrained: the repository's synthetic GDSLAB export (to 20 %); drained: a lab CSV with a
  // column mapping (strains in %, stresses in kPa).
  Fixture f;
  write_file(f.dir / "drained.csv",
             "Axial strain (%),Deviator stress (kPa),Mean effective stress (kPa),Volumetric strain (%)\n"
             "0,0,400,0\n0.5,150,450,0.1\n1.0,250,483.3,0.15\n1.5,300,500,0.1\n2.0,320,506.7,0.0\n");
  write_file(f.dir / "map.toml", "loading = \"CIDC\"\n[columns]\neps_a = \"Axial strain\"\nq = \"Deviator stress\"\n"
                                 "p = \"Mean effective stress\"\neps_v = \"Volumetric strain\"\n");
  const std::string gds = std::string(GRAINLAB_SOURCE_DIR) + "/examples/lab/synthetic_gdslab.csv";
  auto d = f.parse("[drained]\nlab = \"drained.csv\"\nmapping = \"map.toml\"\n[undrained]\nlab = \"" + gds +
                   "\"\n[shear]\nstrain_rate_per_s = 5.0\n[misfit]\neps_end = 0.02\npoints = 5\n"
                   "[parameters.mu]\nlo = 0.2\nhi = 0.8\n");
  ASSERT_TRUE(d) << d.error().message;
  EXPECT_EQ(d->drained->lab.format, "csv");
  EXPECT_EQ(d->undrained->lab.format, "gdslab");
  // Grid point 1 % of the drained CSV: q = 250 kPa, ε_v = 0.15 %, p' = 483.3 kPa.
  EXPECT_NEAR(d->drained->lab.grid.q[2], 250e3, 1e-6);
  EXPECT_NEAR(d->drained->lab.grid.eps_v[2], 0.0015, 1e-12);
  EXPECT_NEAR(d->drained->lab.grid.p[2], 483.3e3, 1e-6);
  // The GDSLAB file at 1 % axial strain: q = 280.122 kPa, p' = 296.121 kPa (its row at 1.000 %).
  EXPECT_NEAR(d->undrained->lab.grid.q[2], 280.122e3, 1.0);
  EXPECT_NEAR(d->undrained->lab.grid.p[2], 296.121e3, 1.0);
  EXPECT_NEAR(d->undrained->spec.shear.p0, 400e3, 1.0);  // default p0': the lab's
}

TEST(CalibrationConfig, EvaluateAssignments) {
  const dem::ContactLaw law = dem::default_contact_law();
  auto v = parse_assignments("mu=0.45, kn_N_per_m=3e7,ks_N_per_m=1e7", law);
  ASSERT_TRUE(v) << v.error().message;
  EXPECT_EQ(v->at("mu"), 0.45);
  EXPECT_EQ(v->at("kn_N_per_m"), 3e7);
  EXPECT_EQ(v->at("ks_N_per_m"), 1e7);
  EXPECT_FALSE(parse_assignments("phi=3", law));
  auto renamed = parse_assignments("k_n=3e7", law);
  ASSERT_FALSE(renamed);
  EXPECT_NE(renamed.error().message.find("'k_n' is now 'kn_N_per_m'"), std::string::npos) << renamed.error().message;
  EXPECT_FALSE(parse_assignments("dashpot_mode=1", law));  // a text key is not a fitted parameter
  EXPECT_FALSE(parse_assignments("mu=abc", law));
  EXPECT_FALSE(parse_assignments("mu", law));
  EXPECT_FALSE(parse_assignments("mu=1,mu=2", law));
  EXPECT_FALSE(parse_assignments("", law));
  auto bad = law_with(law, {{"kn_N_per_m", -1.0}});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("k_n"), std::string::npos) << bad.error().message;
  auto l = law_with(law, {{"mu", 0.3}, {"damping_normal", 0.2}});
  ASSERT_TRUE(l) << l.error().message;
  const auto p = dem::contact_law_params(*l);
  EXPECT_EQ(std::get<double>(p.at("mu")), 0.3);
  EXPECT_EQ(std::get<double>(p.at("damping_normal")), 0.2);
  EXPECT_EQ(std::get<double>(p.at("kn_N_per_m")), 3e7);  // the rest from the base law
}

}  // namespace
}  // namespace grainlab::calibration
