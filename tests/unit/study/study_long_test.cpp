// Outside CI (label long): the drained Cu = 1.1 validation — quasi-static at the paper fidelity's
// rate (test 1's specimen) and the critical-state friction angle (a larger loose specimen) — and
// the default study end to end.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <unistd.h>

#include "config/config.hpp"
#include "study/study.hpp"

namespace grainlab::study {
namespace {
namespace fs = std::filesystem;

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() / ("grainlab-long-" + name + "-" + std::to_string(::getpid()));
}

StudyDef default_def(const std::vector<std::string>& sets = {}) {
  auto c = config::Config::parse(default_study_toml(Fidelity::Quick), "default");
  EXPECT_TRUE(c);
  EXPECT_TRUE(c->apply_overrides(sets));
  auto d = parse_study(*c);
  EXPECT_TRUE(d) << d.error().message;
  return *d;
}

// q at ε_a = x by linear interpolation of a run's history (from summary-independent rows).
std::vector<std::pair<double, double>> q_curve(const fs::path& dir) {
  std::vector<std::pair<double, double>> c;
  std::ifstream i(dir / "history.csv");
  std::string line;
  std::getline(i, line);
  while (std::getline(i, line)) {
    std::vector<double> v;
    std::size_t pos = 0;
    while (pos <= line.size()) {
      const auto comma = line.find(',', pos);
      v.push_back(std::stod(line.substr(pos, comma - pos)));
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
    c.emplace_back(v[1], v[7]);  // eps_a, q_kPa
  }
  return c;
}

double mean_q(const std::vector<std::pair<double, double>>& c, double from, double to) {
  double s = 0;
  int n = 0;
  for (auto [e, q] : c)
    if (e >= from && e <= to) {
      s += q;
      ++n;
    }
  return n ? s / n : NAN;
}

// The half-rate check runs on Table 2 test 1's specimen (2429 spheres, 12 mm, e0 = 0.691 by the
// friction-adjusted preparation): at the quick study's 500 spheres (9.5 grains between
// frictionless walls) q fluctuated by ±5–10 % between 2 % windows (docs/triaxial.md §7), so the
// check needs the paper's size. At the paper fidelity's own rate (0.5 /s) and half of it, from one
// consolidated specimen (the second test starts from the first one's specimen.ckpt): the claim
// that matters is that the rate the study runs at is quasi-static. 2 vs 1 /s differ by 6 % (a
// rate effect) and runs 10 % apart in rate scatter by up to 4 % in 2 % windows, hence the 5 %
// tolerance on windows. Measured by the same recipe through `grainlab triaxial --specimen`:
// within 5 % in every window (max 4.7 %). ≈ 1 h.
TEST(Validation, DrainedCu11HalfRateIsQuasiStatic) {
  auto c = config::Config::parse(default_study_toml(Fidelity::Paper), "default-paper");
  ASSERT_TRUE(c);
  auto d = parse_study(*c);
  ASSERT_TRUE(d) << d.error().message;
  TestSpec spec = d->tests.front();  // test 1: Cu = 1.1, CIDC, 2429 spheres
  ASSERT_EQ(spec.shear.drainage, triaxial::Drainage::Drained);
  ASSERT_EQ(spec.specimen.spheres, 2429u);
  ASSERT_EQ(spec.shear.strain_rate, 0.5);
  spec.threads = 2;
  const fs::path a = temp("rate"), b = temp("half-rate");
  auto ra = run_test(spec, a, {});
  ASSERT_TRUE(ra) << ra.error().message;
  TestSpec half = spec;
  half.specimen.source = SpecimenSource::Checkpoint;
  half.specimen.path = a / "specimen.ckpt";
  half.shear.strain_rate = spec.shear.strain_rate / 2;
  auto rb = run_test(half, b, {});
  ASSERT_TRUE(rb) << rb.error().message;
  const double phi = ra->summary.document["results"]["critical_state"]["phi_cs_deg"].get<double>();
  const double phi_half = rb->summary.document["results"]["critical_state"]["phi_cs_deg"].get<double>();
  std::cout << "phi_cs = " << phi << " deg at " << spec.shear.strain_rate << " /s, " << phi_half << " deg at "
            << half.shear.strain_rate << " /s\n";
  // φ_cs at this size is 19–19.8° (below the 21°–25° of the test below): the box is 13 grains
  // wide and its frictionless walls lower the strength (docs/triaxial.md §7); printed, not checked.
  // The same q(eps_a) at half the rate: mean q over 2 % strain windows within 5 %.
  const auto qa = q_curve(a), qb = q_curve(b);
  for (double e = 0.02; e < 0.20; e += 0.02) {
    const double x = mean_q(qa, e - 0.01, e + 0.01), y = mean_q(qb, e - 0.01, e + 0.01);
    std::cout << "eps_a " << e << ": q = " << x << " vs " << y << " kPa\n";
    EXPECT_NEAR(x, y, 0.05 * y) << "eps_a " << e;
  }
  fs::remove_all(a);
  fs::remove_all(b);
}

// φ_cs of the study's spheres (μ = 0.453, k_n = 3e7, k_s = 1e7 N/m, damping 0.628, frictionless
// walls) from a loose Cu = 1.1 specimen (radius growth with μ throughout) that contracts to the
// critical state without a peak or a shear band, in a box large enough for the wall layers not
// to decide it: 10 000 spheres, ≈ 23 grains wide. Measured with the CLI (docs/triaxial.md §7): φ_cs
// 19.2° at 2429 spheres (1 /s); at 10 000, 21.4° at 2 /s but ≈ 19.6° at 1 /s (a rate effect), so
// this test is expected to fail on the bound. The contact stress gives less still (18.5–19°). Spheres with μ ≈ 0.45: about 21°–25°. At the
// paper's rate 0.5 /s (the rate shown quasi-static above); ≈ 1 h on 2 threads.
TEST(Validation, DrainedCu11CriticalStateFrictionAngle) {
  const std::string toml = R"([study]
name = "phi-cs"
jobs = 1

[materials.m]
density_kg_per_m3 = 2500
kn_N_per_m = 3.0e7
ks_N_per_m = 1.0e7
mu = 0.453
mu_wall = 0.0
damping = 0.628

[gradings.g]
cu = 1.1
d50_mm = 0.9

[specimens.s]
grading = "g"
material = "m"
spheres = 10000
seed = 1
prep_friction = -1

[consolidation]
unbalanced_tolerance = 1e-3

[shear]
p0_kPa = 400
final_strain = 0.20
output_interval = 0.001
strain_rate_per_s = 0.5

[tests.loose]
index = 1
specimen = "s"
loading = "CIDC"
)";
  auto c = config::Config::parse(toml, "phi-cs");
  ASSERT_TRUE(c);
  auto d = parse_study(*c);
  ASSERT_TRUE(d) << d.error().message;
  TestSpec spec = d->tests.front();
  spec.threads = 2;
  const fs::path dir = temp("phi-cs");
  auto r = run_test(spec, dir, {});
  ASSERT_TRUE(r) << r.error().message;
  const auto& cs = r->summary.document["results"]["critical_state"];
  const double phi = cs["phi_cs_deg"].get<double>();
  std::cout << "phi_cs = " << phi << " deg, e_cs = " << cs["e_cs"] << ", deps_v/deps_a = " << cs["deps_v_deps_a"]
            << ", dq/deps_a = " << cs["dq_deps_a_kPa"] << " kPa\n";
  // The interior (measurement sphere) beside it: at 1 /s on this recipe 18.3° against the walls'
  // 20.1°; the walls carry a local-damping stress that grows with the box (docs/triaxial.md §7).
  const auto& ci = r->summary.document["results"]["critical_state_interior"];
  std::cout << "interior: phi_cs = " << ci["phi_cs_deg"] << " deg, e_cs = " << ci["e_cs"] << "\n";
  EXPECT_GE(phi, 21.0);
  EXPECT_LE(phi, 25.0);
  // A critical state: the volume has stopped changing over the last 2 % (measured 0.019 at 2 /s).
  EXPECT_LT(std::abs(cs["deps_v_deps_a"].get<double>()), 0.05);
  fs::remove_all(dir);
}

// The default study (Table 2 at D_r = 0.42, quick) end to end: every test either finishes with its
// specimen at D_r = 0.42 ± 0.03 against the index void ratios it records, or is listed as out of
// the preparation's reach (until the index void ratios converged, test 5's D_r = 0.42 lay looser
// than its e_max; docs/triaxial.md §6a). Every index void ratio a D_r is measured against ended
// at equilibrium or by its settle rule, never at the step cap (docs/specimens.md §4; the built-in
// study reads them from data/index-library). No trend in Cu is asserted: whether the study's
// trend appears at equal D_r is a result (docs/triaxial.md §6c), not a property of the code.
TEST(DefaultStudy, RunsEndToEndWithEverySpecimenAtItsRelativeDensity) {
  const fs::path dir = temp("default-study");
  auto r = run_study(default_def(), dir, {});
  ASSERT_TRUE(r) << r.error().message;
  std::cout << r->table;
  ASSERT_EQ(r->runs.size(), 5u);
  for (const auto& f : r->failed)
    EXPECT_TRUE(f.state_not_reached) << f.test << ": " << f.message;  // only "state not reached" is allowed
  std::size_t finished = 0;
  for (const auto& run : r->runs) {
    if (run.summary.document.is_null()) continue;
    ++finished;
    const auto& st = run.summary.document["specimen"]["state"];
    const double e_min = st["index_void_ratios"]["e_min"].get<double>();
    const double e_max = st["index_void_ratios"]["e_max"].get<double>();
    const double e0 = run.summary.document["specimen"]["e0"].get<double>();
    const double dr = (e_max - e0) / (e_max - e_min);  // recomputed from the recorded references
    EXPECT_NEAR(dr, 0.42, 0.03) << run.dir;
    EXPECT_NEAR(st["D_r"].get<double>(), dr, 1e-9) << run.dir;
    EXPECT_NE(st["index_void_ratios"]["e_min_end"].get<std::string>(), "step cap") << run.dir;
    EXPECT_NE(st["index_void_ratios"]["e_max_end"].get<std::string>(), "step cap") << run.dir;
    EXPECT_TRUE(std::isfinite(run.summary.document["results"]["q_s"]["q_kPa"].get<double>())) << run.dir;
    EXPECT_TRUE(fs::exists(run.dir / "history.csv"));
  }
  EXPECT_GE(finished, 4u);  // tests 1–4 (Cu 1.1, 1.4, 2.5) are within reach
  EXPECT_TRUE(fs::exists(dir / "study.json"));
  EXPECT_TRUE(fs::exists(dir / "study_table.txt"));
  EXPECT_TRUE(r->json["fits"].contains("q_s"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace grainlab::study
