// Unit tests of src/packing (CI-sized: a few hundred spheres at most, seconds each).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <utility>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "packing/random_placement.hpp"
#include "support/loose_cloud.hpp"
#include "packing/specimen.hpp"
#include "packing/text_packing.hpp"

namespace gp = grainlab::packing;
namespace gd = grainlab::dem;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("grainlab_packing_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

gd::World small_world(std::size_t n, std::uint64_t seed) { return grainlab::test::loose_cloud_world(n, seed); }

}  // namespace

TEST(Expansion, EndsExactlyAtTheTargetVoidRatio) {
  gd::World w = small_world(120, 3);
  const double e_target = 1.2;
  auto steps = gp::expand_to_void_ratio(w, e_target, 1e-3);
  ASSERT_TRUE(steps) << steps.error().message;
  const auto m = w.measure();
  EXPECT_NEAR(m.void_ratio, e_target, 1e-10);
  // Steps: ln((1 + e_place)/(1 + e_target))/(3 ln(1 + rate)), rounded up (the last step exact).
  const double e_place = 1.0 / 0.25 - 1.0;
  const double expected = std::log((1 + e_place) / (1 + e_target)) / (3 * std::log(1 + 1e-3));
  EXPECT_EQ(*steps, static_cast<std::uint64_t>(std::ceil(expected)));
  EXPECT_FALSE(gp::expand_to_void_ratio(w, 2.0, 1e-3));  // already denser: an error
}

// With an inertial-number cap the growth does not reach the target stress by impacts. At a low
// stress (frictionless, 50 kPa: the stiffness ratio k_n/(p d) is then 7e5) the uncapped growth
// (max_rate throughout) stops in a loose gas-like cloud; the capped one ends much denser.
// A compaction arrested at a void ratio stops at the first check at or below it, unconverged.
TEST(Compaction, StopsAtTheRequestedVoidRatio) {
  gd::World w = small_world(200, 7);
  gp::CompactionDef c;
  c.target_stress = 400e3;
  c.stop_void_ratio = 1.5;  // the cloud starts at e = 3 (jams near 1.0): the walls close in
  auto r = grainlab::control::consolidate(w, c);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(r->stopped_at_void_ratio);
  EXPECT_FALSE(r->converged);
  EXPECT_LE(r->final.void_ratio, 1.5);
  EXPECT_GT(r->final.void_ratio, 1.47);  // walls at ≤ 0.5 m/s move ≤ 0.01 in e between checks
}

// The settle rule ends a compaction that never meets its unbalanced tolerance once e has changed
// by less than settle_e_change over settle_window steps with the stress on target; without the
// rule the same compaction runs to max_steps.
TEST(Compaction, SettlesWhenTheVoidRatioStopsChanging) {
  auto run = [](std::uint64_t window) {
    gd::World w = small_world(200, 7);
    grainlab::control::GrowthDef g;
    g.target_stress = 400e3;
    EXPECT_TRUE(grainlab::control::grow_to_stress(w, g));
    gp::CompactionDef c;
    c.target_stress = 400e3;
    c.unbalanced_tolerance = 1e-12;  // never met
    c.max_steps = 150000;
    c.check_every = 100;
    c.settle_window = window;
    c.settle_e_change = 1e-4;
    std::vector<std::pair<std::uint64_t, double>> e_at;
    auto r = grainlab::control::consolidate(w, c, [&](std::uint64_t s, const gd::Measures& m) { e_at.emplace_back(s, m.void_ratio); });
    EXPECT_TRUE(r) << r.error().message;
    return std::pair{*r, e_at};
  };
  const auto [settled, e_at] = run(5000);
  EXPECT_TRUE(settled.settled);
  EXPECT_FALSE(settled.converged);
  EXPECT_LT(settled.steps, 150000u);  // measured: settled at 130 000 (e 0.93892), capped run to 150 000
  // The contract, from the recorded checks: e at the end and one window earlier within 1e-4.
  const std::uint64_t end = e_at.back().first;
  ASSERT_GE(end, 5000u);
  const auto earlier = std::find_if(e_at.begin(), e_at.end(), [&](const auto& p) { return p.first == end - 5000; });
  ASSERT_NE(earlier, e_at.end());
  EXPECT_LT(std::abs(e_at.back().second - earlier->second), 1e-4);
  for (double s : {settled.final.wall_stress.x, settled.final.wall_stress.y, settled.final.wall_stress.z})
    EXPECT_NEAR(s, 400e3, 0.005 * 400e3);
  const auto [capped, unused] = run(0);
  EXPECT_FALSE(capped.settled);
  EXPECT_EQ(capped.steps, 150000u);
}

// The limit note of a missed target inside the range reached names the largest inversion of the
// trials. Data: the 12 friction trials of the main job's test 5 (Cu 5, 1000 spheres, target
// 0.5501 ± 0.0028; docs/triaxial.md §6a): μ_prep 0.394 gave 0.5455 and 0.421 gave 0.5186.
// Monotone trials (or inversions within the tolerance) give no clause.
TEST(PrepSearch, NonMonotoneTrialsAreNamedInTheLimitNote) {
  const std::pair<double, double> data[] = {{0.05000, 0.52969}, {0.10017, 0.51989}, {0.20609, 0.54493},
                                            {0.23278, 0.54002}, {0.27925, 0.53720}, {0.34480, 0.54485},
                                            {0.39409, 0.54547}, {0.42115, 0.51856}, {0.62796, 0.55569},
                                            {0.59439, 0.55684}, {0.53959, 0.55532}, {0.49083, 0.55576}};
  std::vector<gp::PrepIteration> trials;
  for (const auto& [mu, e0] : data) {
    gp::PrepIteration it;
    it.parameter = mu;
    it.e0 = e0;
    trials.push_back(it);
  }
  const std::string note = gp::non_monotone_trials_note(trials, 0.0028, "mu_prep");
  EXPECT_NE(note.find("not monotone in mu_prep"), std::string::npos) << note;
  EXPECT_NE(note.find("0.3941 gave e0 0.5455, 0.4212 gave 0.5186"), std::string::npos) << note;
  std::vector<gp::PrepIteration> monotone = trials;
  std::sort(monotone.begin(), monotone.end(), [](const auto& a, const auto& b) { return a.parameter < b.parameter; });
  std::vector<double> e;
  for (const auto& it : monotone) e.push_back(it.e0);
  std::sort(e.begin(), e.end());
  for (std::size_t k = 0; k < e.size(); ++k) monotone[k].e0 = e[k];
  EXPECT_EQ(gp::non_monotone_trials_note(monotone, 0.0028, "mu_prep"), "");
  // An inversion smaller than the tolerance is not one (0.0098 between the first two trials).
  EXPECT_EQ(gp::non_monotone_trials_note({trials[0], trials[1]}, 0.01, "mu_prep"), "");
  EXPECT_NE(gp::non_monotone_trials_note({trials[0], trials[1]}, 0.0028, "mu_prep"), "");
}

TEST(PrepSearch, CreepAfterTheTestFrictionIsRestoredIsNamedInTheLimitNote) {
  // Table 2 test 5's 1000-sphere box without mass scaling (docs/triaxial.md §6a): three trials
  // arrested at e = 0.5508 (target 0.5501 + the arrest offset), then with μ_test restored
  // compacted to 0.5429 (servo converged), 0.5334 and 0.5261 (both still creeping at the cap).
  const double e0[] = {0.54285, 0.53341, 0.52608};
  const bool converged[] = {true, false, false};
  std::vector<gp::PrepIteration> trials;
  for (int k = 0; k < 3; ++k) {
    gp::PrepIteration it;
    it.parameter = 0.05 * (k + 1);
    it.e0 = e0[k];
    it.e_restored = 0.55085;
    it.converged = converged[k];
    trials.push_back(it);
  }
  const std::string note = gp::restored_creep_note(trials, 0.5501, 0.0028);
  EXPECT_NE(note.find("3 of 3 trials compacted on by 0.0080-0.0248 (to e0 0.5261-0.5429; 2 of them still moving"),
            std::string::npos) << note;
  EXPECT_NE(note.find(": 3 reached the target with mu_prep and lost it"), std::string::npos) << note;
  EXPECT_NE(note.find("does not keep the state it is prepared in"), std::string::npos) << note;
  // Creep within the tolerance is not named; nor are trials without a restore (the study method).
  trials[1].e0 = trials[2].e0 = 0.5500;
  trials[0].e_restored = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(gp::restored_creep_note(trials, 0.5501, 0.0028), "");
  trials[2].e_restored = 0.5510;
  trials[2].e0 = 0.5447;
  const std::string one = gp::restored_creep_note(trials, 0.5501, 0.0028);
  EXPECT_NE(one.find("1 of 2 trials compacted on by 0.0063-0.0063 (to e0 0.5447-0.5447; 1 of them"), std::string::npos) << one;
  // A trial that crept from looser than the target to just above it lost nothing: no verdict.
  trials[2].e_restored = 0.5600;
  trials[2].e0 = 0.5510;
  const std::string above = gp::restored_creep_note(trials, 0.5501, 0.0028);
  EXPECT_NE(above.find("1 of 2 trials compacted on by 0.0090"), std::string::npos) << above;
  EXPECT_EQ(above.find("lost it"), std::string::npos) << above;
}

TEST(RelativeDensity, Definition) {
  EXPECT_DOUBLE_EQ(gp::relative_density(0.9, 0.9, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(gp::relative_density(0.5, 0.9, 0.5), 1.0);
  EXPECT_DOUBLE_EQ(gp::relative_density(0.8, 1.0, 0.6), 0.5);
}

TEST(TextPacking, RoundTripIsExact) {
  gd::World w = small_world(80, 5);
  ASSERT_TRUE(w.step(50));
  const fs::path d = fresh_dir("text");
  ASSERT_TRUE(gp::write_text_packing(w, d / "p.txt"));
  EXPECT_FALSE(gp::write_text_packing(w, d / "p.txt"));  // never overwrites
  auto t = gp::read_text_packing(d / "p.txt");
  ASSERT_TRUE(t) << t.error().message;
  const auto& p = w.particles();
  ASSERT_EQ(t->radii.size(), p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    const std::size_t id = p.id[k];
    EXPECT_EQ(t->radii[id], p.r[k]);
    EXPECT_EQ(t->centres[id].x, p.x[k].x);
    EXPECT_EQ(t->centres[id].y, p.x[k].y);
    EXPECT_EQ(t->centres[id].z, p.x[k].z);
  }
  EXPECT_EQ(t->box.hi.x, w.walls().hi.x);
  EXPECT_EQ(t->box.lo.z, w.walls().lo.z);
  fs::remove_all(d);
}

TEST(Specimen, SaveAndReloadGiveTheSameStateHash) {
  gd::World w = small_world(100, 7);
  ASSERT_TRUE(gp::expand_to_void_ratio(w, 1.0, 1e-3));
  ASSERT_TRUE(w.step(200));  // contacts with history
  gp::SpecimenFacts f;
  f.method = "study";
  f.seed = 7;
  f.e0 = w.measure().void_ratio;
  f.iterations.push_back({0.7, 0.71, 1234, true, 5e-4, 100});
  gp::Specimen s{std::move(w), f};
  const fs::path d = fresh_dir("save");
  ASSERT_TRUE(gp::save_specimen(s, d));
  EXPECT_FALSE(gp::save_specimen(s, d));  // never overwrites
  auto back = gp::load_specimen(d);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->world.state_hash(), s.world.state_hash());
  EXPECT_EQ(back->facts.e0, f.e0);
  ASSERT_EQ(back->facts.iterations.size(), 1u);
  EXPECT_EQ(back->facts.iterations[0].steps, 1234u);
  // Continuing both gives the same state (the contact history came back).
  ASSERT_TRUE(s.world.step(100));
  ASSERT_TRUE(back->world.step(100));
  EXPECT_EQ(back->world.state_hash(), s.world.state_hash());
  fs::remove_all(d);
}

TEST(Specimen, FactsJsonRejectsOtherFiles) {
  EXPECT_FALSE(gp::parse_facts_json("{\"a\": 1}", "x.json"));
  auto bad = gp::parse_facts_json("{", "y.json");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("y.json"), std::string::npos);
}

TEST(Specimen, BadInputIsRejected) {
  gp::SpecimenDef def;
  auto g = grainlab::grading::GradingCurve::from_points({0.8e-3, 1.0e-3}, {0, 1});
  ASSERT_TRUE(g);
  def.grading = *g;
  def.spheres = 50;
  def.e0 = 3.5;
  auto s = gp::prepare_specimen(def);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("e0"), std::string::npos);
  def.e0 = 0.7;
  def.placement_solid_fraction = 0.7;
  EXPECT_FALSE(gp::prepare_specimen(def));
}

// In CI: a small case of "every Table 2 case reaches its e0 within tolerance" (issue 3); about
// 30–90 s on two cores.
// The friction-adjusted method reaches the requested e0 within ±0.003 (a small Cu = 1.1 case).
TEST(Specimen, FrictionAdjustedReachesE0WithinTolerance) {
  gp::SpecimenDef def;
  grainlab::grading::FamilyDef fd;
  fd.cu = 1.1;
  def.grading = grainlab::grading::make_grading(fd).value();
  // 400 spheres (a 6.3 mm cube): the walls of a smaller box confine e0 to a narrow band
  // (150 spheres: 0.873 at μ_prep = 0 and 0.875 at 0.05), 400 spheres span about 0.77–0.91.
  def.spheres = 400;
  def.e0 = 0.82;
  def.sizing = gp::Sizing::Grading;
  def.method = gp::PrepMethod::FrictionAdjusted;
  def.world.local_damping = 0.628;
  def.world.threads = 2;
  auto s = gp::prepare_specimen(def, [](const std::string& l) { std::printf("%s\n", l.c_str()); });
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_NEAR(s->facts.e0, 0.82, 0.003) << s->facts.limit_note;
  EXPECT_NEAR(s->facts.p, 400e3, 0.005 * 400e3 * 1.01);
  EXPECT_LT(s->facts.unbalanced_max_ratio, 1e-3 * 1.0001);
  EXPECT_GE(s->facts.mu_prep, 0.0);
  EXPECT_LE(s->facts.mu_prep, 0.453);
  // The creep rate of the final servo is reported, over a span of that servo, and read back.
  EXPECT_GT(s->facts.creep_steps, 0u);
  EXPECT_TRUE(std::isfinite(s->facts.creep_rate));
  ASSERT_FALSE(s->facts.iterations.empty());
  EXPECT_GT(s->facts.iterations.back().creep_steps, 0u);
  auto back = gp::facts_from_json(gp::facts_json(s->facts), "facts");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->creep_rate, s->facts.creep_rate);
  EXPECT_EQ(back->creep_steps, s->facts.creep_steps);
  // Each trial records the void ratio at which μ_test was restored: at or below the arrest void
  // ratio e0 + arrest_offset when arrested (the arrest is checked every few steps, so it stops
  // just past it), and what the restored servo started from, so the e0 it ended at is a
  // compaction from it (the restored servo compacts; it does not unload by more than the stress
  // tolerance's elastic share).
  ASSERT_EQ(back->iterations.size(), s->facts.iterations.size());
  for (std::size_t k = 0; k < s->facts.iterations.size(); ++k) {
    const auto& it = s->facts.iterations[k];
    ASSERT_TRUE(std::isfinite(it.e_restored)) << "trial " << k;
    EXPECT_GT(it.e_restored, it.e0 - 1e-3) << "trial " << k;
    if (it.arrested) {
      EXPECT_LE(it.e_restored, def.e0 + def.arrest_offset) << "trial " << k;
    }
    EXPECT_EQ(back->iterations[k].e_restored, it.e_restored);
  }
  // Files from before the field (absent) and study-method trials (null) read as NaN; a value of
  // the wrong type is refused like any other field's, never read as "no restore".
  nlohmann::json j = gp::facts_json(s->facts);
  j["iterations"][0]["e_restored"] = nullptr;
  auto null_back = gp::facts_from_json(j, "facts");
  ASSERT_TRUE(null_back) << null_back.error().message;
  EXPECT_TRUE(std::isnan(null_back->iterations[0].e_restored));
  j["iterations"][0].erase("e_restored");
  auto old_back = gp::facts_from_json(j, "facts");
  ASSERT_TRUE(old_back) << old_back.error().message;
  EXPECT_TRUE(std::isnan(old_back->iterations[0].e_restored));
  j["iterations"][0]["e_restored"] = "0.8";
  auto wrong = gp::facts_from_json(j, "facts.json");
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().message.find("facts.json"), std::string::npos) << wrong.error().message;
}

namespace {

// An imported packing that cannot be what it claims is refused with the reason: diameters written
// as radii (every neighbour overlapping by about a radius), a sphere outside the box, a box with
// max < min, too few spheres; the same packing with its true radii is read.
TEST(TextPacking, ChecksOverlapsTheBoxAndTheSphereCount) {
  const fs::path d = fs::temp_directory_path() / ("grainlab-packcheck-" + std::to_string(::getpid()));
  fs::create_directories(d);
  auto write = [&](const char* name, double r_written, const char* box, int n_side) {
    std::ofstream o(d / name);
    o << "# box " << box << "\n";
    for (int i = 0; i < n_side; ++i)
      for (int j = 0; j < n_side; ++j)
        for (int k = 0; k < n_side; ++k)  // a simple cubic lattice of touching spheres, r = 0.5 mm
          o << (i + 0.5) * 1e-3 << " " << (j + 0.5) * 1e-3 << " " << (k + 0.5) * 1e-3 << " " << r_written << "\n";
    return d / name;
  };
  auto good = gp::read_text_packing(write("good.txt", 0.5e-3, "0 0 0 0.003 0.003 0.003", 3));
  ASSERT_TRUE(good) << good.error().message;
  EXPECT_EQ(good->centres.size(), 27u);
  auto doubled = gp::read_text_packing(write("doubled.txt", 1.0e-3, "-0.001 -0.001 -0.001 0.004 0.004 0.004", 3));
  ASSERT_FALSE(doubled);
  EXPECT_NE(doubled.error().message.find("overlap by more than 0.05 of the smaller radius"), std::string::npos)
      << doubled.error().message;
  EXPECT_NE(doubled.error().message.find("were diameters written as radii?"), std::string::npos);
  auto outside = gp::read_text_packing(write("outside.txt", 0.5e-3, "0 0 0 0.002 0.003 0.003", 3));
  ASSERT_FALSE(outside);
  EXPECT_NE(outside.error().message.find("beyond the box"), std::string::npos) << outside.error().message;
  auto flipped = gp::read_text_packing(write("flipped.txt", 0.5e-3, "0.003 0 0 0 0.003 0.003", 3));
  ASSERT_FALSE(flipped);
  EXPECT_NE(flipped.error().message.find("max ≤ min"), std::string::npos) << flipped.error().message;
  auto few = gp::read_text_packing(write("few.txt", 0.5e-3, "0 0 0 0.002 0.002 0.002", 2));
  ASSERT_FALSE(few);
  EXPECT_NE(few.error().message.find("8 spheres: expected at least 10"), std::string::npos) << few.error().message;
  // An explicit, larger bound accepts the overlapping packing (the study key packing_max_overlap).
  gp::PackingChecks loose;
  loose.max_overlap = 1.5;
  EXPECT_TRUE(gp::read_text_packing(d / "doubled.txt", loose));
  fs::remove_all(d);
}

}  // namespace


// The measurement sphere (docs/specimens.md): centred in the box, radius half the smallest side
// minus d_max. One sphere of r = 1 mm at the centre of a 10 mm box: radius 5 − 2 = 3 mm, the
// sphere wholly inside, so the solid fraction is (1/3)³ and e = 26. A box of 4 mm (below
// 2 d_max + 2 d_max) has none: radius 0 and NaN, never a number that reads as a void ratio.
TEST(MeasurementSphere, AnalyticVoidRatioAndNoneInATooSmallBox) {
  gd::WorldDef def;
  const gd::SphereInit one[] = {{{5e-3, 5e-3, 5e-3}, 1e-3, 2500.0}};
  auto w = gd::World::create(def, one, gd::WallBox{{0, 0, 0}, {10e-3, 10e-3, 10e-3}});
  ASSERT_TRUE(w) << w.error().message;
  const gp::MeasurementSphere ms = gp::measurement_sphere(*w);
  ASSERT_TRUE(ms.exists());
  EXPECT_NEAR(ms.radius, 3e-3, 1e-15);
  EXPECT_NEAR(ms.void_ratio, 26.0, 1e-9);

  const gd::SphereInit packed[] = {{{1e-3, 1e-3, 1e-3}, 1e-3, 2500.0}, {{3e-3, 3e-3, 3e-3}, 1e-3, 2500.0}};
  auto small = gd::World::create(def, packed, gd::WallBox{{0, 0, 0}, {4e-3, 4e-3, 4e-3}});
  ASSERT_TRUE(small) << small.error().message;
  const gp::MeasurementSphere none = gp::measurement_sphere(*small);
  EXPECT_FALSE(none.exists());
  EXPECT_TRUE(std::isnan(none.void_ratio));
}
