// Specimens asked for at a state (docs/specimens.md §8): a D_r target lands within its tolerance
// against the index void ratios it was measured against; the index void ratios are cached by
// their inputs, reused for the same inputs only; a ψ target is e_cs(p0') + ψ on the grading's
// critical state line; a tiny [csl] study fits a line from its drained tests and reports ψ.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <unistd.h>

#include "analysis/critical_state_line.hpp"
#include "config/config.hpp"
#include "study/specimen_state.hpp"
#include "study/study.hpp"
#include "support/laws.hpp"

namespace grainlab::study {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

fs::path temp(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("grainlab-state-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

Expected<StudyDef> parse_study_text(const std::string& text, const std::string& file = "s.toml") {
  auto c = config::Config::parse(text, file);
  if (!c) return c.error();
  return parse_study(*c);
}

SpecimenSpec small_spec(std::size_t n) {
  SpecimenSpec s;
  s.method = SpecimenSpec::Method::Prepared;
  s.grading.cu = 1.5;
  s.grading.d50_m = 0.9e-3;
  s.spheres = n;
  s.seed = 2;
  s.world.particle_law = test::linear_law(3e7, 1e7, 0.453);
  s.world.wall_law = test::linear_law(3e7, 1e7, 0.0);
  s.world.local_damping = 0.628;
  return s;
}

TEST(SpecimenState, RelativeDensityTargetLandsAndTheIndexCacheIsUsedForTheSameInputsOnly) {
  const fs::path cache = temp("cache");
  SpecimenSpec s = small_spec(150);
  s.state = {StateKind::RelativeDensity, 0.5};
  IndexSettings st;
  auto req = index_request(s, st, 2);
  ASSERT_TRUE(req) << req.error().message;
  EXPECT_EQ(req->spheres, 150u);  // the specimen's own sphere count
  auto first = cached_index_void_ratios(*req, cache, {}, {});  // no index library: computed
  ASSERT_TRUE(first) << first.error().message;
  EXPECT_FALSE(first->from_cache);
  const auto& v = first->values;
  ASSERT_GT(v.e_max, v.e_min);
  EXPECT_GT(v.e_min, 0.4);  // spheres in a wall box: looser than random close packing (e 0.56)
  EXPECT_LT(v.e_max, 1.2);
  EXPECT_TRUE(fs::exists(first->file));
  // The same inputs (threads are not one): read back, exactly.
  req->world.threads = 1;
  auto again = cached_index_void_ratios(*req, cache);
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_TRUE(again->from_cache);
  EXPECT_EQ(again->values.e_min, v.e_min);
  EXPECT_EQ(again->values.e_max, v.e_max);
  EXPECT_EQ(again->file, first->file);
  EXPECT_LT(again->lookup_seconds, 0.5 * v.wall_seconds);
  // Changed inputs are another record, never the old one.
  auto other = *req;
  other.mu_high = 0.8;
  EXPECT_NE(index_cache_name(index_inputs_json(other)), index_cache_name(index_inputs_json(*req)));
  // A record whose inputs were edited is refused, not used.
  {
    std::ifstream in(first->file);
    json rec = json::parse(in);
    rec["inputs"]["spheres"] = 151;
    std::ofstream(first->file) << rec.dump();
  }
  auto tampered = cached_index_void_ratios(*req, cache);
  ASSERT_FALSE(tampered);
  EXPECT_NE(tampered.error().message.find("inputs differ"), std::string::npos) << tampered.error().message;
  {
    std::ifstream in(first->file);
    json rec = json::parse(in);
    rec["inputs"]["spheres"] = 150;
    std::ofstream(first->file) << rec.dump();
  }
  // The specimen at D_r = 0.5 against these index void ratios.
  StateReference ref;
  ref.target = s.state;
  ref.p0 = 400e3;
  ref.index = *again;
  ASSERT_TRUE(resolve_target(s, ref));
  EXPECT_NEAR(s.target_e0, v.e_max - 0.5 * (v.e_max - v.e_min), 1e-12);
  EXPECT_LE(s.e_tolerance, relative_density_tolerance * (v.e_max - v.e_min) + 1e-15);
  s.state_ref = ref;
  triaxial::ConsolidationDef c;
  c.rest_check_inertial_times = 0;
  auto sp = prepare_specimen(s, c);
  ASSERT_TRUE(sp) << sp.error().message;
  const json& state = sp->facts.at("state");
  const double d_r = state.at("D_r").get<double>();
  EXPECT_NEAR(d_r, 0.5, 0.03) << state.dump();  // the issue's tolerance (prepared to ±0.02)
  EXPECT_NEAR(d_r, (v.e_max - sp->facts.at("e0").get<double>()) / (v.e_max - v.e_min), 1e-12);
  EXPECT_EQ(state.at("target").at("kind"), "relative_density");
  EXPECT_TRUE(state.at("index_void_ratios").at("from_cache").get<bool>());
  EXPECT_TRUE(state.at("psi").is_null());  // no critical state line
  fs::remove_all(cache);
}

// The index compactions run on true masses whatever the specimen's own mass scaling (the μ = 1
// e_max packing's rolling creep depends on the fines' inertia: Cu 2.5 at 800 spheres, e_max 0.6905
// scaled below 0.5 mm against 0.6611 unscaled, docs/triaxial.md §6f); `[index] mass_scaling_d_mm`
// scales them on purpose, and one at or below the grading's d_min (no sphere is finer) is the
// unscaled request under the unscaled key. Cu 1.5, d50 0.9 mm, log-linear: d_min = 0.6 mm.
TEST(SpecimenState, IndexRequestsUseTrueMassesUnlessTheIndexSettingsScaleThem) {
  SpecimenSpec plain = small_spec(150), scaled = small_spec(150);
  scaled.mass_scaling_d_m = 0.8e-3;
  auto a = index_request(plain, IndexSettings{}, 1), b = index_request(scaled, IndexSettings{}, 1);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(b->mass_scaling_d_m, 0.0);
  EXPECT_EQ(index_cache_name(index_inputs_json(*a)), index_cache_name(index_inputs_json(*b)));
  IndexSettings st;
  st.mass_scaling_d_m = 0.8e-3;
  auto c = index_request(plain, st, 1);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->mass_scaling_d_m, 0.8e-3);
  EXPECT_NE(index_cache_name(index_inputs_json(*c)), index_cache_name(index_inputs_json(*a)));
  ASSERT_NEAR(c->grading.d_min(), 0.6e-3, 1e-12);
  for (double below : {0.6e-3, 0.5e-3}) {
    st.mass_scaling_d_m = below;
    auto d = index_request(plain, st, 1);
    ASSERT_TRUE(d);
    EXPECT_EQ(d->mass_scaling_d_m, 0.0) << below;
    EXPECT_EQ(index_cache_name(index_inputs_json(*d)), index_cache_name(index_inputs_json(*a))) << below;
  }
}

// An index record of a box too small for a measurement sphere writes null there (not 0, which
// read as a void ratio), and reads it back as NaN; a number round-trips exactly.
// The index library (data/index-library): a record of exactly the request's inputs is read
// (copied into the cache with its origin), not computed; one whose inputs differ is refused with
// the file named; without the library the same request would be computed. The record here is
// made by hand, so its values (0.55, 0.85) can only come from it.
TEST(SpecimenState, IndexLibraryRecordIsCopiedIntoTheCacheForTheSameInputsOnly) {
  const fs::path lib = temp("library"), cache = temp("library-cache");
  SpecimenSpec s = small_spec(150);
  s.state = {StateKind::RelativeDensity, 0.42};
  auto req = index_request(s, IndexSettings{}, 1);
  ASSERT_TRUE(req) << req.error().message;
  packing::IndexVoidRatios v;
  v.e_min = 0.55;
  v.e_max = 0.85;
  v.e_min_end = v.e_max_end = "equilibrium";
  const json inputs = index_inputs_json(*req);
  const fs::path folder = lib / index_cache_name(inputs);
  fs::create_directories(folder);
  {
    std::ofstream out(folder / "index.json");
    out << json{{"schema", "grainlab.index_void_ratios/1"}, {"inputs", inputs}, {"result", index_result_json(v)},
                {"provenance", {{"host", "test"}}}}.dump(1);
  }
  auto got = cached_index_void_ratios(*req, cache, {}, {lib});
  ASSERT_TRUE(got) << got.error().message;
  EXPECT_FALSE(got->from_cache);
  EXPECT_EQ(got->library, folder / "index.json");
  EXPECT_EQ(got->values.e_min, 0.55);
  EXPECT_EQ(got->values.e_max, 0.85);
  ASSERT_TRUE(fs::exists(got->file));  // the copy in the cache
  {
    std::ifstream in(got->file);
    const json rec = json::parse(in);
    EXPECT_EQ(rec.at("copied_from").get<std::string>(), (folder / "index.json").string());
    EXPECT_EQ(rec.at("inputs"), inputs);
  }
  // Read again: from the cache now, still naming the library record it came from.
  auto again = cached_index_void_ratios(*req, cache, {}, {lib});
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_TRUE(again->from_cache);
  EXPECT_EQ(again->library, folder / "index.json");
  EXPECT_EQ(again->values.e_max, 0.85);
  // The state record names it.
  StateReference ref;
  ref.target = s.state;
  ref.index = *again;
  EXPECT_EQ(state_json(ref, 0.7).at("index_void_ratios").at("from_index_library").get<std::string>(),
            (folder / "index.json").string());
  // A library record whose inputs were edited is refused, naming the file.
  fs::remove_all(cache);
  {
    std::ifstream in(folder / "index.json");
    json rec = json::parse(in);
    in.close();
    rec["inputs"]["spheres"] = 151;
    std::ofstream out(folder / "index.json");
    out << rec.dump(1);
  }
  auto edited = cached_index_void_ratios(*req, cache, {}, {lib});
  ASSERT_FALSE(edited);
  EXPECT_NE(edited.error().message.find((folder / "index.json").string()), std::string::npos) << edited.error().message;
  EXPECT_NE(edited.error().message.find("index library"), std::string::npos) << edited.error().message;
  fs::remove_all(lib);
  fs::remove_all(cache);
}

TEST(SpecimenState, IndexRecordWritesNullWhereThereIsNoMeasurementSphere) {
  packing::IndexVoidRatios r;
  r.e_min = 0.4863;
  r.e_max = 0.61;
  r.e_min_end = "step cap";
  r.e_max_end = "equilibrium";
  r.e_max_measurement_sphere = 0.6234;
  const json j = json::parse(index_result_json(r).dump());
  EXPECT_TRUE(j.at("e_min_measurement_sphere").is_null());
  EXPECT_EQ(j.at("e_max_measurement_sphere").get<double>(), 0.6234);
  auto back = parse_index_result_json(j, "record");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_TRUE(std::isnan(back->e_min_measurement_sphere));
  EXPECT_EQ(back->e_max_measurement_sphere, 0.6234);
  EXPECT_EQ(back->e_min, 0.4863);
}

TEST(SpecimenState, StateParameterTargetIsOnTheCriticalStateLine) {
  // A line e_cs = 0.9 − 0.05 (p'/p_a)^0.7, hand-written as a published one would be.
  const json csl = {{"e_gamma", 0.9}, {"lambda", 0.05}, {"xi", 0.7}, {"p_ref_kPa", 101.325}};
  SpecimenSpec s = small_spec(100);
  s.state = {StateKind::StateParameter, -0.04};
  StateReference ref;
  ref.target = s.state;
  ref.p0 = 400e3;
  auto line = critical_state_line(csl, "hand-written line");
  ASSERT_TRUE(line) << line.error().message;
  ref.csl = *line;
  ASSERT_TRUE(resolve_target(s, ref));
  const double e_cs = 0.9 - 0.05 * std::pow(400.0 / 101.325, 0.7);
  EXPECT_NEAR(s.target_e0, e_cs - 0.04, 1e-12);
  const json j = state_json(ref, e_cs + 0.01);
  EXPECT_NEAR(j.at("psi").get<double>(), 0.01, 1e-12);
  EXPECT_NEAR(j.at("e_cs_at_p0").get<double>(), e_cs, 1e-12);
  // Without a line the target cannot be resolved, and says why.
  StateReference none = ref;
  none.csl.reset();
  auto r = resolve_target(s, none);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("critical state line"), std::string::npos);
}

TEST(SpecimenState, StudyFileKeys) {
  const std::string base = R"([materials.glass]
mu = 0.453
[gradings.g]
cu = 1.5
[specimens.a]
grading = "g"
material = "glass"
spheres = 100
[tests.t]
specimen = "a"
loading = "CIUC"
)";
  auto parse = [](const std::string& text) { return parse_study_text(text); };
  auto dr = parse(base + "[specimens.a.x]\n");  // (a sub-table is an unknown key)
  EXPECT_FALSE(dr);
  auto ok = parse(std::string(base).replace(base.find("spheres = 100"), 13, "spheres = 100\nrelative_density = 0.3"));
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(ok->tests[0].specimen.state.kind, StateKind::RelativeDensity);
  EXPECT_EQ(ok->tests[0].specimen.method, SpecimenSpec::Method::Prepared);
  auto both = parse(std::string(base).replace(base.find("spheres = 100"), 13, "spheres = 100\nrelative_density = 0.3\ne0 = 0.7"));
  ASSERT_FALSE(both);
  EXPECT_NE(both.error().message.find("give one of e0, relative_density and state_parameter"), std::string::npos);
  auto growth = parse(std::string(base).replace(base.find("spheres = 100"), 13,
                                                "spheres = 100\nrelative_density = 0.3\nmethod = \"growth\""));
  ASSERT_FALSE(growth);
  EXPECT_NE(growth.error().message.find("cannot aim at a relative_density"), std::string::npos);
  auto range = parse(std::string(base).replace(base.find("spheres = 100"), 13, "spheres = 100\nrelative_density = 1.3"));
  ASSERT_FALSE(range);
  EXPECT_NE(range.error().message.find("s.toml:9"), std::string::npos) << range.error().message;
  auto psi = parse(std::string(base).replace(base.find("spheres = 100"), 13, "spheres = 100\nstate_parameter = -0.05"));
  ASSERT_FALSE(psi);
  EXPECT_NE(psi.error().message.find("add a [csl] table"), std::string::npos) << psi.error().message;
  auto one_level = parse(base + "[csl]\np0_kPa = [400]\n");
  ASSERT_FALSE(one_level);
  EXPECT_NE(one_level.error().message.find("at least 2 stresses"), std::string::npos);
}

// A bad record in the cache stops the study before any index void ratio is computed: every
// request is looked up first (a record in the cache, then the libraries), and only the ones
// found nowhere are computed. Here the second grading's record is corrupt; the first grading's,
// which is not cached, must not have been computed when the error comes.
TEST(SpecimenState, ABadCachedIndexRecordStopsTheStudyBeforeAnyComputation) {
  const std::string text = R"([materials.glass]
mu = 0.453
[gradings.g]
cu = 1.5
[gradings.h]
cu = 1.3
[specimens.a]
grading = "g"
material = "glass"
spheres = 100
relative_density = 0.3
[specimens.b]
grading = "h"
material = "glass"
spheres = 100
relative_density = 0.3
[tests.t]
specimen = "a"
loading = "CIUC"
[tests.u]
specimen = "b"
loading = "CIUC"
)";
  auto d = parse_study_text(text);
  ASSERT_TRUE(d) << d.error().message;
  ASSERT_EQ(d->tests.size(), 2u);
  const fs::path cache = temp("bad-record");
  auto name_of = [&](const TestSpec& t) {
    auto req = index_request(t.specimen, d->index, 1);
    EXPECT_TRUE(req);
    return index_cache_name(index_inputs_json(*req));
  };
  const fs::path first = cache / name_of(d->tests[0]), bad = cache / name_of(d->tests[1]) / "index.json";
  ASSERT_NE(first, bad.parent_path());
  fs::create_directories(bad.parent_path());
  std::ofstream(bad) << "{ not json";
  StudyOptions o;
  o.index_libraries = {};
  auto r = resolve_specimen_states(*d, cache, 2, o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find(bad.string()), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("unreadable"), std::string::npos) << r.error().message;
  EXPECT_FALSE(fs::exists(first)) << "the other grading's index void ratios were computed before the error";
  fs::remove_all(cache);
}

TEST(SpecimenState, TinyCslStudyFitsALineAndReportsPsi) {
  // Plumbing, not physics: two drained tests of 120 spheres to 3 % give two critical-state
  // points, a line with ξ fixed (2 levels), and ψ of the study's own test against it.
  const fs::path dir = temp("csl");
  const std::string text = R"([study]
name = "tiny-csl"
jobs = 2
[materials.glass]
mu = 0.453
[gradings.g]
cu = 1.5
[specimens.a]
grading = "g"
material = "glass"
spheres = 120
e0 = 0.85
e_tolerance = 0.05
[consolidation]
unbalanced_tolerance = 0.05
rest_check_inertial_times = 0
[shear]
strain_rate_per_s = 10.0
final_strain = 0.004
output_interval = 0.001
[outputs]
snapshots = []
[csl]
p0_kPa = [100, 800]
e0 = 0.85
final_strain = 0.03
[tests.u]
specimen = "a"
loading = "CIUC"
)";
  auto d = parse_study_text(text, "tiny.toml");
  ASSERT_TRUE(d) << d.error().message;
  ASSERT_TRUE(d->csl.compute);
  auto r = run_study(*d, dir, {});
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_EQ(r->csl.size(), 1u);
  const auto& rec = r->csl.at("g");
  EXPECT_FALSE(rec.from_cache);
  EXPECT_TRUE(fs::exists(rec.dir / "csl.json"));
  EXPECT_TRUE(fs::exists(rec.dir / "csl.svg"));
  auto fit = analysis::parse_csl_json(rec.line.record, "csl");
  ASSERT_TRUE(fit) << fit.error().message;
  EXPECT_TRUE(fit->xi_fixed);
  EXPECT_EQ(rec.line.fit.e_gamma, fit->e_gamma);
  EXPECT_EQ(rec.line.record.at("points").size(), 2u);
  const json& st = r->runs[0].summary.document.at("specimen").at("state");
  const double e0 = r->runs[0].summary.document.at("specimen").at("e0").get<double>();
  EXPECT_NEAR(st.at("psi").get<double>(), e0 - (*fit)(400e3), 1e-12);
  EXPECT_NE(r->table.find("psi"), std::string::npos);
  // A second run reads the line from the cache.
  auto again = run_study(*d, dir, {});
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_TRUE(again->csl.at("g").from_cache);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace grainlab::study
