// CI-sized checks of the triaxial protocol (SPEC §7) on a few hundred spheres: consolidation
// reaches p0' monotonically, CIUC keeps the volume exact, CIDC holds σ3 at p0', wall and
// Love–Weber stresses agree, the history has the documented columns, and an interrupted test
// resumes bit-identically.
#include <gtest/gtest.h>

#include <algorithm>

#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <iostream>
#include <numbers>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/scratch.hpp"
#include "labdata/history.hpp"
#include "packing/servo_compaction.hpp"
#include "study/runner.hpp"
#include "triaxial/protocol.hpp"
#include "support/laws.hpp"

namespace grainlab::triaxial {
namespace {
namespace fs = std::filesystem;

constexpr double p0 = 400e3;

dem::WorldDef study_world() {
  dem::WorldDef w;
  w.particle_law = test::linear_law(3.0e7, 1.0e7, 0.453);
  w.wall_law = test::linear_law(3.0e7, 1.0e7, 0.0);
  w.local_damping = 0.628;
  return w;
}

// The process's scratch folder, removed at exit (tests/support/scratch.hpp).
fs::path temp_dir() { return test::scratch_dir("triaxial-test"); }

// A 300-sphere specimen (Cu = 1.5, d50 = 0.9 mm) compacted to 100 kPa, saved once.
const fs::path& loose_specimen() {
  static const fs::path path = [] {
    packing::DenseAssemblyDef d;
    d.grading.d50_m = 0.9e-3;
    d.grading.cu = 1.5;
    d.spheres = 300;
    d.seed = 7;
    d.world = study_world();
    d.compaction.target_stress = 100e3;
    d.compaction.stress_tolerance = 0.05;
    d.compaction.unbalanced_tolerance = 0.1;
    d.compaction.max_steps = 20000;  // a loose start: consolidate() below does the real work
    const auto t0 = std::chrono::steady_clock::now();
    std::uint64_t last = 0;
    auto a = packing::build_dense_assembly(d, [&](std::uint64_t st, const dem::Measures& m) { last = st; (void)m; });
    std::cout << "build " << last << " compaction steps " << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s e=" << a->world.measure().void_ratio << "\n";
    EXPECT_TRUE(a) << (a ? "" : a.error().message);
    fs::path p = temp_dir() / "loose.ckpt";
    EXPECT_TRUE(a->world.save_checkpoint(p));
    return p;
  }();
  return path;
}

// The same specimen consolidated to p0' = 400 kPa, saved once.
struct Consolidated {
  fs::path path;
  ConsolidationReport report;
};
const Consolidated& consolidated() {
  static const Consolidated c = [] {
    auto w = dem::World::load_checkpoint(loose_specimen());
    EXPECT_TRUE(w);
    ConsolidationDef def;
    def.p0 = p0;
    def.unbalanced_tolerance = 1e-2;  // CI size; the default 1e-3 takes ~0.5 M steps here
    const auto t0 = std::chrono::steady_clock::now();
    auto rep = consolidate(*w, def);
    std::cout << "consolidation " << rep->steps << " steps " << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s\n";
    EXPECT_TRUE(rep) << (rep ? "" : rep.error().message);
    Consolidated out{temp_dir() / "consolidated.ckpt", *rep};
    EXPECT_TRUE(w->save_checkpoint(out.path));
    return out;
  }();
  return c;
}

TEST(Consolidation, ReachesP0MonotonicallyWithinTolerances) {
  const auto& c = consolidated();
  const ConsolidationReport& r = c.report;
  ASSERT_TRUE(r.converged) << "steps " << r.steps;
  EXPECT_LT(r.max_stress_error, 0.005);
  EXPECT_LT(r.final.unbalanced_max_ratio, 1e-2);
  ASSERT_GE(r.trace.size(), 3u);
  // Monotone: the specimen only compacts (e never rises by more than 1e-4 between checks) and
  // no axis stress overshoots p0' by more than 6 % (an axis of this loose 300-sphere specimen
  // carries ~50 wall contacts; measured overshoots during local collapses reach 5.4 %).
  double e_prev = 1e9;
  for (const auto& pt : r.trace) {
    for (double s : pt.sigma) EXPECT_LT(s, p0 * 1.06) << "overshoot at step " << pt.step;
    EXPECT_LT(pt.void_ratio, e_prev + 1e-4) << "not monotone at step " << pt.step;
    e_prev = pt.void_ratio;
  }
  // The check it claims: the final state, measured afresh.
  auto w = dem::World::load_checkpoint(c.path);
  ASSERT_TRUE(w);
  const auto m = w->measure();
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(m.wall_stress[a], p0, 0.005 * p0);
  // Static state: Love–Weber mean stress equals the wall mean stress within 2 %.
  EXPECT_NEAR(m.love_weber_stress.trace() / 3, (m.wall_stress.x + m.wall_stress.y + m.wall_stress.z) / 3, 0.02 * p0);
}

// A specimen that can never meet the unbalanced criterion (tolerance 1e-15) ends "settled" once
// its stresses are on target and e has stopped changing over the window, reported as not
// converged; with the rule off it runs to max_steps.
TEST(Consolidation, SettlesWhenTheUnbalancedCriterionCannotBeMet) {
  // From a checkpoint, with the rule at `settle_inertial_times` (0 = off); the end state is saved.
  auto run = [](const fs::path& from, double settle_inertial_times, std::uint64_t max_steps, const fs::path& save) {
    auto w = dem::World::load_checkpoint(from);
    EXPECT_TRUE(w);
    const double e_start = w->measure().void_ratio;
    ConsolidationDef def;
    def.p0 = p0;
    def.unbalanced_tolerance = 1e-15;
    def.settle_inertial_times = settle_inertial_times;
    def.settle_e_change = 1e-5;
    def.max_steps = max_steps;
    auto rep = consolidate(*w, def);
    EXPECT_TRUE(rep) << (rep ? "" : rep.error().message);
    if (!save.empty()) {
      EXPECT_TRUE(w->save_checkpoint(save));
    }
    return std::pair{*rep, e_start};
  };
  const fs::path settled_ckpt = temp_dir() / "settled.ckpt";
  const auto [settled, e_start] = run(consolidated().path, 20, 2'000'000, settled_ckpt);
  EXPECT_TRUE(settled.settled);
  EXPECT_FALSE(settled.converged);
  // The window is 20 inertial times d̄·sqrt(ρ/p0'), computed here by hand.
  {
    auto w = dem::World::load_checkpoint(consolidated().path);
    ASSERT_TRUE(w);
    const auto& p = w->particles();
    double r_sum = 0, mass = 0, vol = 0;
    for (std::size_t k = 0; k < p.size(); ++k) {
      r_sum += p.r[k];
      mass += 1.0 / p.inv_m[k];
      vol += 4.0 / 3.0 * std::numbers::pi * std::pow(p.r[k], 3);
    }
    const double t_i = 2 * r_sum / static_cast<double>(p.size()) * std::sqrt(mass / vol / p0);
    EXPECT_NEAR(static_cast<double>(settled.settle_window), 20 * t_i / w->time_step(), 1.0);
  }
  EXPECT_GE(settled.steps, settled.settle_window);
  EXPECT_LT(settled.steps, 2'000'000u);
  EXPECT_LT(settled.max_stress_error, 0.005);
  // Settled means: e moved less than settle_e_change over the last window (the trace has one
  // point per 500-step check). This loose 300-sphere specimen, converged at a ratio of 1e-2,
  // first creeps on: measured e 0.86966 -> 0.85999 before it settles.
  std::cout << "settled after " << settled.steps << " steps (window " << settled.settle_window << "), e "
            << e_start << " -> " << settled.final.void_ratio << "\n";
  const std::uint64_t window_checks = (settled.settle_window + 499) / 500;  // the watch compares whole checks
  ASSERT_GT(settled.trace.size(), window_checks);
  const auto& last = settled.trace.back();
  const auto& before = settled.trace[settled.trace.size() - 1 - window_checks];
  EXPECT_LT(std::abs(last.void_ratio - before.void_ratio), 1e-5 + 1e-12);
  EXPECT_LE(settled.final.void_ratio, e_start);
  // The creep rate it reports over that window is bounded by the rule: |Δe| < 1e-5 over it.
  {
    auto w = dem::World::load_checkpoint(consolidated().path);
    ASSERT_TRUE(w);
    const double bound = 1e-5 / ((1 + settled.final.void_ratio) * static_cast<double>(settled.settle_window) * w->time_step());
    EXPECT_LT(std::abs(settled.creep_rate), 1.05 * bound);
  }
  // From the settled state: with the rule on it settles again at the first check that completes
  // one window; with it off it runs to its cap.
  const auto [again, e1] = run(settled_ckpt, 20, 2'000'000, {});
  EXPECT_TRUE(again.settled);
  EXPECT_EQ(again.steps, window_checks * 500);
  const auto [capped, e2] = run(settled_ckpt, 0, 2 * settled.settle_window, {});
  EXPECT_FALSE(capped.settled);
  EXPECT_FALSE(capped.converged);
  EXPECT_EQ(capped.steps, (2 * settled.settle_window + 499) / 500 * 500);  // whole checks of 500 steps
}

ShearTest shear(dem::World& w, Drainage d, double final_strain, double rate = 10.0) {
  ShearDef def;
  def.drainage = d;
  def.p0 = p0;
  def.strain_rate = rate;
  def.final_strain = final_strain;
  def.output_interval = 1e-3;
  auto t = ShearTest::start(w, def);
  EXPECT_TRUE(t) << (t ? "" : t.error().message);
  auto r = t->advance(w, 1.0, 100'000'000);
  EXPECT_TRUE(r && *r);
  return std::move(t.value());
}

TEST(Ciuc, ConstantVolumeIsExactAndPorePressureFollows) {
  auto w = dem::World::load_checkpoint(consolidated().path);
  ASSERT_TRUE(w);
  const double v0 = w->walls().volume();
  auto t = shear(*w, Drainage::Undrained, 0.03);
  const auto& h = t.history();
  ASSERT_EQ(h.size(), 31u);  // rows at 0, 0.1 %, ..., 3 %
  EXPECT_GE(h.back().eps_a, 0.03);
  EXPECT_LT(t.summary(*w).max_abs_eps_v, 1e-12);  // round-off only (must be < 1e-6)
  EXPECT_LT(std::abs(w->walls().volume() - v0) / v0, 1e-12);
  // Equal lateral strains.
  const auto& s = t.state();
  EXPECT_NEAR(w->walls().length(0) / s.lx0, w->walls().length(1) / s.ly0, 1e-12);
  for (const auto& r : h) {
    EXPECT_NEAR(r.eps_v, 0.0, 1e-12);
    EXPECT_DOUBLE_EQ(r.du, p0 - 0.5 * (r.sigma2 + r.sigma3));
    EXPECT_NEAR(r.q, r.sigma1 - 0.5 * (r.sigma2 + r.sigma3), 1e-9 * p0);
  }
  // The platens moved by the imposed strain rate: ε_a = ε̇·t.
  EXPECT_NEAR(h.back().eps_a, 10.0 * h.back().t, 1e-9);
  // Undrained shear of a medium-dense specimen: q grows from 0 to a clear deviator.
  EXPECT_NEAR(h.front().q, 0.0, 0.02 * p0);
  EXPECT_GT(h.back().q, 0.1 * p0);
}

TEST(Cidc, LateralStressHeldAtP0AndWallsAgreeWithLoveWeber) {
  auto w = dem::World::load_checkpoint(consolidated().path);
  ASSERT_TRUE(w);
  const double rate = 2.5;  // at 10 /s q_LW differs from q_walls by up to 8 % of p0' (not quasi-static)
  auto t = shear(*w, Drainage::Drained, 0.015, rate);
  const auto sm = t.summary(*w);
  double dq = 0;
  for (const auto& r : t.history()) dq = std::max(dq, std::abs(r.q_lw - r.q) / p0);
  std::cout << "rate " << rate << " max |q_lw - q|/p0 = " << dq << " max p dev " << sm.max_lw_deviation << " s3err " << sm.max_sigma3_error << " " << sm.mean_sigma3_error << " maxI " << sm.max_inertial << "\n";
  EXPECT_LT(sm.mean_sigma3_error, 0.01);
  EXPECT_LT(sm.max_sigma3_error, 0.03);
  for (const auto& r : t.history()) {
    EXPECT_DOUBLE_EQ(r.du, 0.0);
    EXPECT_NEAR(r.eps_d, r.eps_a - r.eps_v / 3, 1e-15);
    // Wall and Love–Weber stresses: p' within 3 %, q within 5 % of p0' (measured at 2.5 /s on
    // this specimen with two engine builds: p' 0.4–0.9 %, q 2.8–3.5 %; at 10 /s q differs by 8 %).
    EXPECT_NEAR(r.p_lw, r.p, 0.03 * r.p) << "eps_a " << r.eps_a;
    EXPECT_NEAR(r.q_lw, r.q, 0.05 * p0) << "eps_a " << r.eps_a;
  }
  EXPECT_GT(t.history().back().q, 0.3 * p0);  // drained: q rises towards ~ p0'·(M·...)
  {
    // Why the two differ in shear: Σ_p over every sphere of (force on it) ⊗ (x_p − x_c) turns the
    // boundary tractions into the contact (Love–Weber) stress, so σ_wall − σ_LW = −(1/V)Σ_p f_p ⊗
    // (x_p − x_c) with f_p the contact force on p (exact up to the wall overlap, ~1e-6 here).
    // f_p = m·a_p − F_damp,p: the local damping's resistance to the mean flow (it acts on the
    // absolute velocity, which grows with the distance from the centre) and inertia. Measured on
    // 2429 spheres at 1 /s: the damping part is 95–100 % of it, 3 % of q (docs/triaxial.md §7).
    const dem::Measures m = w->measure();
    const auto& pp = w->particles();
    const dem::WallBox& b = w->walls();
    const Vec3 c = 0.5 * (b.lo + b.hi);
    const double alpha = w->def().local_damping;
    Mat3 a, d;
    for (std::size_t k = 0; k < pp.size(); ++k) {
      a += outer(pp.f[k], pp.x[k] - c);
      Vec3 fd;  // the damping force of the last step, with the sign of the velocity it used
      for (int i = 0; i < 3; ++i) fd[i] = -alpha * std::abs(pp.f[k][i]) * ((pp.v[k][i] > 0) - (pp.v[k][i] < 0));
      d += outer(fd, pp.x[k] - c);
    }
    const double vol = b.volume();
    auto qof = [](double zz, double xx, double yy) { return zz - 0.5 * (xx + yy); };
    const double q_wall = qof(m.wall_stress.z, m.wall_stress.x, m.wall_stress.y);
    const Mat3& lw = m.love_weber_stress;
    const double q_lw = qof(lw(2, 2), lw(0, 0), lw(1, 1));
    const double q_a = qof(a(2, 2), a(0, 0), a(1, 1)) / vol, q_d = qof(d(2, 2), d(0, 0), d(1, 1)) / vol;
    std::cout << "q_wall - q_lw = " << q_wall - q_lw << " Pa, -q_A = " << -q_a << " Pa, damping part " << q_d << " Pa\n";
    EXPECT_NEAR(q_wall - q_lw, -q_a, 1e-4 * p0);
    EXPECT_GT(q_wall - q_lw, 0.0);  // the walls see more: compression against the damping
    // Most of it is the damping's (measured here: 97 %; the rest is inertia).
    EXPECT_NEAR(q_d, -q_a, 0.2 * std::abs(q_a));
  }
  EXPECT_GT(sm.max_inertial, 0.0);
  // I = ε̇·d50·√(ρ/p'): check the first row by hand.
  const auto& s = t.state();
  EXPECT_NEAR(t.history().front().inertial, rate * s.d50 * std::sqrt(s.density / t.history().front().p), 1e-15);
}

TEST(History, ColumnsAreTheAnalysisContractAndReadBack) {
  auto w = dem::World::load_checkpoint(consolidated().path);
  ASSERT_TRUE(w);
  auto t = shear(*w, Drainage::Undrained, 0.005);
  const std::string csv = history_csv(t.history());
  EXPECT_EQ(csv.find("nan"), std::string::npos);
  auto run = labdata::parse_history(csv, "history.csv");
  ASSERT_TRUE(run) << run.error().message;
  ASSERT_EQ(run->read.curve.size(), t.history().size());
  // Every column of the format, each row as long as the header (a value added to the row and
  // not to labdata::history_columns, or the reverse, fails here).
  EXPECT_EQ(run->columns.size(), labdata::history_columns().size());
  const std::string header = csv.substr(0, csv.find('\n'));
  const std::string row = csv.substr(header.size() + 1, csv.find('\n', header.size() + 1) - header.size() - 1);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), std::count(row.begin(), row.end(), ','));
  for (std::size_t k = 0; k < t.history().size(); ++k) {
    EXPECT_DOUBLE_EQ(run->read.curve.q[k], t.history()[k].q);  // shortest round-trip text, kPa → Pa
  }
}

TEST(History, InteriorColumnsAreFilledAndAVersion3StateFileResumes) {
  auto w = dem::World::load_checkpoint(consolidated().path);
  ASSERT_TRUE(w);
  auto t = shear(*w, Drainage::Undrained, 0.004);
  // The 300-sphere box has room for a measurement sphere: the interior columns are finite.
  for (const HistoryRow& r : t.history()) {
    EXPECT_TRUE(std::isfinite(r.q_ms) && std::isfinite(r.p_ms) && std::isfinite(r.e_ms));
    EXPECT_GT(r.p_ms, 0.0);
    EXPECT_GT(r.e_ms, 0.0);
  }
  // A state file as the build before the interior columns wrote it (version 3: each row without
  // its last three doubles) resumes, with those three empty (NaN) in its rows.
  const fs::path v4 = temp_dir() / "v4.state", v3 = temp_dir() / "v3.state", ck = temp_dir() / "v.ckpt";
  ASSERT_TRUE(t.save(v4));
  ASSERT_TRUE(w->save_checkpoint(ck));
  std::string bytes;
  {
    std::ifstream i(v4, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(i), {});
  }
  const std::size_t head = 16 + sizeof(std::uint32_t) + sizeof(ShearState) + sizeof(std::uint64_t);
  const std::size_t row = sizeof(HistoryRow), row3 = row - 3 * sizeof(double);
  const std::size_t n = t.history().size();
  ASSERT_EQ(bytes.size(), head + n * row);
  std::string old = bytes.substr(0, head);
  const std::uint32_t three = 3;
  std::memcpy(old.data() + 16, &three, sizeof three);
  for (std::size_t k = 0; k < n; ++k) old += bytes.substr(head + k * row, row3);
  {
    std::ofstream o(v3, std::ios::binary);
    o << old;
  }
  auto w3 = dem::World::load_checkpoint(ck);
  ASSERT_TRUE(w3);
  auto t3 = ShearTest::resume(*w3, v3);
  ASSERT_TRUE(t3) << t3.error().message;
  ASSERT_EQ(t3->history().size(), n);
  for (std::size_t k = 0; k < n; ++k) {
    const HistoryRow &a = t.history()[k], &b = t3->history()[k];
    EXPECT_EQ(std::memcmp(&a, &b, row3), 0) << "row " << k;
    EXPECT_TRUE(std::isnan(b.q_ms) && std::isnan(b.p_ms) && std::isnan(b.e_ms));
  }
  // Their cells are empty, and the analysis reads the file without them.
  const std::string csv = history_csv(t3->history());
  EXPECT_EQ(csv.find("nan"), std::string::npos);
  auto run = labdata::parse_history(csv, "history.csv");
  ASSERT_TRUE(run) << run.error().message;
  EXPECT_EQ(run->columns.count("q_ms_kPa"), 0u);
  EXPECT_EQ(run->read.curve.size(), n);
  // Another version is refused, naming the file and the versions this build reads.
  std::string bad = bytes;
  const std::uint32_t two = 2;
  std::memcpy(bad.data() + 16, &two, sizeof two);
  {
    std::ofstream o(v3, std::ios::binary | std::ios::trunc);
    o << bad;
  }
  auto tb = ShearTest::resume(*w3, v3);
  ASSERT_FALSE(tb);
  EXPECT_NE(tb.error().message.find("unsupported state version 2"), std::string::npos) << tb.error().message;
}

study::TestSpec small_spec(Drainage d, double final_strain) {
  study::TestSpec s;
  s.name = "small";
  s.index = 1;
  s.specimen.source = study::SpecimenSource::Checkpoint;
  s.specimen.path = consolidated().path;
  s.consolidation.p0 = p0;
  s.shear.drainage = d;
  s.shear.p0 = p0;
  s.shear.strain_rate = 10.0;
  s.shear.final_strain = final_strain;
  s.snapshot_strains = {0.0, 0.01};
  s.contact_network = true;
  return s;
}

TEST(Runner, InterruptedTestResumesBitIdentically) {
  for (Drainage d : {Drainage::Undrained, Drainage::Drained}) {
    const auto spec = small_spec(d, 0.015);
    const fs::path a = temp_dir() / (std::string("straight-") + std::string(to_string(d)));
    const fs::path b = temp_dir() / (std::string("resumed-") + std::string(to_string(d)));
    auto ra = study::run_test(spec, a, {});
    ASSERT_TRUE(ra) << ra.error().message;
    ASSERT_EQ(ra->status, study::RunOutcome::Status::Finished);
    study::RunOptions stop_early;
    stop_early.interrupt_at_strain = 0.0065;
    auto rb1 = study::run_test(spec, b, stop_early);
    ASSERT_TRUE(rb1) << rb1.error().message;
    ASSERT_EQ(rb1->status, study::RunOutcome::Status::Interrupted);
    // Without --resume the folder is refused; with it the test continues.
    EXPECT_FALSE(study::run_test(spec, b, {}));
    study::RunOptions resume;
    resume.resume = true;
    auto rb2 = study::run_test(spec, b, resume);
    ASSERT_TRUE(rb2) << rb2.error().message;
    ASSERT_EQ(rb2->status, study::RunOutcome::Status::Finished);
    EXPECT_EQ(ra->final_state_hash, rb2->final_state_hash);
    auto read = [](const fs::path& p) {
      std::ifstream i(p);
      std::stringstream s;
      s << i.rdbuf();
      return s.str();
    };
    EXPECT_EQ(read(a / "history.csv"), read(b / "history.csv"));
    EXPECT_FALSE(fs::exists(b / "shear.state"));
    for (const char* f : {"summary.json", "specimen.ckpt", "consolidation.csv", "snapshots/eps_00.000_spheres.vtp",
                          "snapshots/eps_01.000_walls.vtp", "snapshots/eps_01.000_contacts.vtp", "snapshots/spheres.pvd"})
      EXPECT_TRUE(fs::exists(b / f)) << f;
    // A finished test is not recomputed.
    auto again = study::run_test(spec, a, {});
    ASSERT_TRUE(again);
    EXPECT_EQ(again->status, study::RunOutcome::Status::AlreadyDone);
    // The summary carries the analysis results and the checks.
    EXPECT_EQ(ra->summary.document["results"]["schema"], "grainlab.results/1");
    EXPECT_EQ(ra->summary.document["test"]["loading"], std::string(to_string(d)));
    // The typed record the run returned is the one its summary.json reads back as (stresses go
    // through kPa in the file: equal to a few ulp).
    const study::TestSummary& now = ra->summary;
    const study::TestSummary& file = again->summary;
    auto near = [](double x, double y) { return (std::isnan(x) && std::isnan(y)) || std::abs(x - y) <= 1e-14 * std::abs(x); };
    EXPECT_EQ(file.name, now.name);
    EXPECT_EQ(file.loading, now.loading);
    EXPECT_TRUE(near(file.p0, now.p0));
    EXPECT_EQ(file.strain_rate, now.strain_rate);
    EXPECT_EQ(file.max_inertial_number, now.max_inertial_number);
    EXPECT_EQ(file.checks.max_sigma3_error, now.checks.max_sigma3_error);
    EXPECT_EQ(file.warnings, now.warnings);
    EXPECT_EQ(file.specimen.n_spheres, now.specimen.n_spheres);
    EXPECT_EQ(file.specimen.e0, now.specimen.e0);
    EXPECT_EQ(file.specimen.box_mm, now.specimen.box_mm);
    EXPECT_EQ(file.specimen.consolidation.ended, now.specimen.consolidation.ended);
    ASSERT_TRUE(now.results && file.results);
    EXPECT_EQ(file.results->q_s.reached, now.results->q_s.reached);
    EXPECT_TRUE(near(file.results->q_s.q, now.results->q_s.q));
    EXPECT_TRUE(near(file.results->peak.q, now.results->peak.q));
    EXPECT_EQ(file.results->pt.kind, now.results->pt.kind);
    if (now.results->pt.kind != analysis::PtKind::None) {  // (no point is written for "none")
      EXPECT_TRUE(near(file.results->pt.point.p, now.results->pt.point.p));
    }
    EXPECT_EQ(file.results->first_peak.found, now.results->first_peak.found);
    EXPECT_EQ(file.results->critical.valid, now.results->critical.valid);
    EXPECT_EQ(file.results->critical.stationary, now.results->critical.stationary);
    EXPECT_EQ(file.results->critical.M, now.results->critical.M);
    EXPECT_EQ(file.results->critical.phi_cs, now.results->critical.phi_cs);
    EXPECT_EQ(file.results->onset.found, now.results->onset.found);
    EXPECT_TRUE(near(file.results->onset.eps_a, now.results->onset.eps_a));
    EXPECT_EQ(file.document, now.document);
    auto back = labdata::read_run(a);
    EXPECT_TRUE(back) << (back ? "" : back.error().message);
  }
}

// A kill at any write of a run — after the specimen is saved, after run.json marks it saved, and
// inside a shear checkpoint between the World file, the state file and the commit, at the first
// checkpoint and at a later one (where an older pair exists) — leaves a folder that is refused
// without --resume and, resumed, ends with exactly the result of an uninterrupted run (state hash
// and history.csv). The kill is injected (RunOptions::fault_at: std::_Exit, as kill -9).
TEST(Runner, AKillAtAnyWriteResumesToTheUninterruptedResult) {
  GTEST_FLAG_SET(death_test_style, "fast");  // fork at the statement: the specimen is not rebuilt
  auto spec = small_spec(Drainage::Undrained, 0.008);
  spec.checkpoint_every_s = 0;  // a checkpoint after every chunk: several inside this short test
  spec.snapshot_strains = {};
  spec.contact_network = false;
  spec.request = {{"schema", "test"}, {"case", "kill injection"}};
  const fs::path ref_dir = temp_dir() / "kill-reference";
  auto ref = study::run_test(spec, ref_dir, {});
  ASSERT_TRUE(ref) << ref.error().message;
  auto read = [](const fs::path& p) {
    std::ifstream i(p);
    std::stringstream s;
    s << i.rdbuf();
    return s.str();
  };
  const std::string ref_history = read(ref_dir / "history.csv");
  struct Point {
    const char* name;
    int occurrence;
  };
  for (const Point pt : {Point{"specimen.ckpt", 1}, Point{"run.json", 1}, Point{"shear-world", 1}, Point{"shear-state", 1},
                         Point{"shear-commit", 1}, Point{"history", 1}, Point{"shear-world", 2}, Point{"shear-state", 2},
                         Point{"shear-commit", 2}, Point{"history", 2}}) {
    SCOPED_TRACE(std::string(pt.name) + " #" + std::to_string(pt.occurrence));
    const fs::path dir = temp_dir() / fmt::format("kill-{}-{}", pt.name, pt.occurrence);
    study::RunOptions kill;
    kill.fault_at = pt.name;
    kill.fault_occurrence = pt.occurrence;
    EXPECT_EXIT(
        {
          auto r = study::run_test(spec, dir, kill);
          std::_Exit(r ? 0 : 3);  // reached only if the point was never hit (no exit handlers: they
                                  // would clean the parent's temporary folder)
        },
        ::testing::ExitedWithCode(study::fault_exit_code), "");
    ASSERT_TRUE(study::is_interrupted(dir));
    EXPECT_FALSE(study::run_test(spec, dir, {}));  // an unfinished folder needs --resume
    study::RunOptions resume;
    resume.resume = true;
    auto r = study::run_test(spec, dir, resume);
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_EQ(r->status, study::RunOutcome::Status::Finished);
    EXPECT_EQ(r->final_state_hash, ref->final_state_hash);
    EXPECT_EQ(read(dir / "history.csv"), ref_history);
    for (const char* f : {"shear.checkpoint", "shear-a.ckpt", "shear-a.state", "shear-b.ckpt", "shear-b.state"})
      EXPECT_FALSE(fs::exists(dir / f)) << f;
  }
}

// A run into a folder whose request.json differs is refused, naming the keys that differ; the
// same request finds its finished test.
TEST(Runner, AFolderAskedWithOtherInputsIsRefusedNamingTheDifferences) {
  auto spec = small_spec(Drainage::Undrained, 0.002);
  spec.snapshot_strains = {};
  spec.contact_network = false;
  spec.request = {{"material", {{"mu", 0.453}, {"kn_N_per_m", 3e7}}}, {"test", {{"final_strain", 0.002}}}};
  const fs::path dir = temp_dir() / "request-check";
  auto first = study::run_test(spec, dir, {});
  ASSERT_TRUE(first) << first.error().message;
  ASSERT_TRUE(fs::exists(dir / "request.json"));
  auto same = study::run_test(spec, dir, {});
  ASSERT_TRUE(same);
  EXPECT_EQ(same->status, study::RunOutcome::Status::AlreadyDone);
  auto other = spec;
  other.request["material"]["mu"] = 0.3;
  other.request["test"]["loading"] = "CIDC";
  auto r = study::run_test(other, dir, {});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("material.mu: 0.453 → 0.3"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("test.loading: (not set) → \"CIDC\""), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("--force"), std::string::npos);
  EXPECT_FALSE(study::check_folder_request(other, dir));
  EXPECT_TRUE(study::check_folder_request(spec, dir));
}

// SIGINT during the preparation (the stop flag set) ends it at its next check: the run reports
// Interrupted at once, leaves nothing half-made, and the folder is free for the same command.
TEST(Runner, AStopDuringThePreparationEndsItAtOnceAndFreesTheFolder) {
  for (auto method : {study::SpecimenSpec::Method::Growth, study::SpecimenSpec::Method::Prepared}) {
    study::TestSpec spec;
    spec.name = "stopped";
    spec.specimen.source = study::SpecimenSource::Build;
    spec.specimen.grading.cu = 1.5;
    spec.specimen.grading.d50_m = 0.9e-3;
    spec.specimen.spheres = 200;
    spec.specimen.method = method;
    spec.specimen.target_e0 = 0.75;
    spec.specimen.world = study_world();
    spec.request = {{"case", "stop"}};
    const fs::path dir = temp_dir() / fmt::format("stopped-{}", static_cast<int>(method));
    std::atomic<bool> stop{true};
    study::RunOptions o;
    o.stop = &stop;
    const auto t0 = std::chrono::steady_clock::now();
    auto r = study::run_test(spec, dir, o);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->status, study::RunOutcome::Status::Interrupted);
    EXPECT_LT(s, 5.0);  // one check interval, not the whole preparation (tens of seconds)
    EXPECT_FALSE(study::is_interrupted(dir));
    EXPECT_FALSE(fs::exists(dir / "request.json"));
    EXPECT_FALSE(fs::exists(dir / "specimen.ckpt"));
  }
}

}  // namespace
}  // namespace grainlab::triaxial
