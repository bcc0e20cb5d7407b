// The triaxial protocol in the periodic cell (dem/periodic_cell.hpp, docs/periodic_cell.md): the
// same consolidation, CIUC and CIDC as in the wall box, with the cell as the boundary. CI-sized
// (300 spheres): consolidation to p0', exact constant volume, σ3 held, the boundary stress equal
// to every other measure of it (no walls, so no damping stress on them), and an interrupted test
// that resumes bit-identically.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "support/scratch.hpp"
#include "control/stress_servo.hpp"
#include "packing/servo_compaction.hpp"
#include "study/runner.hpp"
#include "triaxial/protocol.hpp"
#include "support/laws.hpp"

namespace grainlab::triaxial {
namespace {
namespace fs = std::filesystem;

constexpr double p0 = 400e3;

// The process's scratch folder, removed at exit (tests/support/scratch.hpp).
fs::path temp_dir() { return test::scratch_dir("periodic-test"); }

// 300 spheres (Cu = 1.5, d50 = 0.9 mm) grown and compacted to 100 kPa in a periodic cell, then
// consolidated to p0' = 400 kPa; saved once.
struct Consolidated {
  fs::path path;
  ConsolidationReport report;
};
const Consolidated& consolidated() {
  static const Consolidated c = [] {
    packing::DenseAssemblyDef d;
    d.grading.d50_m = 0.9e-3;
    d.grading.cu = 1.5;
    d.spheres = 300;
    d.seed = 7;
    d.world.particle_law = test::linear_law(3.0e7, 1.0e7, 0.453);
    d.world.local_damping = 0.628;
    d.world.boundary = dem::Boundary::Periodic;
    d.compaction.target_stress = 100e3;
    d.compaction.stress_tolerance = 0.05;
    d.compaction.unbalanced_tolerance = 0.1;
    d.compaction.max_steps = 20000;
    auto a = packing::build_dense_assembly(d);
    EXPECT_TRUE(a) << (a ? "" : a.error().message);
    EXPECT_TRUE(a->world.periodic());
    ConsolidationDef def;
    def.p0 = p0;
    def.unbalanced_tolerance = 1e-2;
    auto rep = consolidate(a->world, def);
    EXPECT_TRUE(rep) << (rep ? "" : rep.error().message);
    Consolidated out{temp_dir() / "consolidated.ckpt", *rep};
    EXPECT_TRUE(a->world.save_checkpoint(out.path));
    return out;
  }();
  return c;
}

ShearTest shear(dem::World& w, Drainage d, double final_strain, double rate) {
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

}  // namespace

TEST(PeriodicConsolidation, ReachesP0OnEveryAxis) {
  const auto& c = consolidated();
  EXPECT_TRUE(c.report.converged || c.report.settled);
  EXPECT_LT(c.report.max_stress_error, 0.005);
  auto w = dem::World::load_checkpoint(c.path);
  ASSERT_TRUE(w);
  ASSERT_TRUE(w->periodic());
  const Vec3 s = control::boundary_stress(*w);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(s[a], p0, 0.005 * p0) << "axis " << a;
  // The cell stays orthorhombic and the void ratio is the cell's.
  EXPECT_EQ(w->cell().h(0, 1), 0.0);
  const dem::Measures m = w->measure();
  EXPECT_NEAR(m.void_ratio, w->cell().volume() / m.solid_volume - 1, 1e-12);
  RecordProperty("z", std::to_string(m.coordination));
  RecordProperty("z_no_rattlers", std::to_string(m.coordination_no_rattlers));
  RecordProperty("e", std::to_string(m.void_ratio));
  RecordProperty("steps", std::to_string(c.report.steps));
  // A frictional network carries the load: above the isostatic Z = 4 of frictional spheres once
  // the rattlers are left out (at most 6, the frictionless isostatic value, is not a bound here).
  EXPECT_GT(m.coordination_no_rattlers, 4.0);
}

TEST(PeriodicCiuc, ConstantVolumeIsExact) {
  auto w = dem::World::load_checkpoint(consolidated().path);
  ASSERT_TRUE(w);
  const double v0 = w->cell().volume();
  auto t = shear(*w, Drainage::Undrained, 0.03, 10.0);
  const auto& h = t.history();
  ASSERT_EQ(h.size(), 31u);
  EXPECT_LT(t.summary(*w).max_abs_eps_v, 1e-12);
  EXPECT_LT(std::abs(w->cell().volume() - v0) / v0, 1e-12);
  const auto& s = t.state();
  EXPECT_NEAR(w->cell().h(0, 0) / s.lx0, w->cell().h(1, 1) / s.ly0, 1e-12);
  for (const auto& r : h) {
    EXPECT_NEAR(r.eps_v, 0.0, 1e-12);
    EXPECT_DOUBLE_EQ(r.du, p0 - 0.5 * (r.sigma2 + r.sigma3));
  }
  // The cell shortens as the platens of the wall box move: ε_a = ε̇·t.
  EXPECT_NEAR(h.back().eps_a, 10.0 * h.back().t, 1e-9);
  EXPECT_GT(h.back().q, 0.1 * p0);
  // No walls: the interior columns are empty (the whole cell is interior).
  EXPECT_TRUE(std::isnan(h.back().q_ms));
}

TEST(PeriodicCidc, LateralStressHeldAndEveryStressMeasureAgrees) {
  auto w = dem::World::load_checkpoint(consolidated().path);
  ASSERT_TRUE(w);
  // At 10 /s, where the wall box's q_walls and q_LW differ by 8 % of p0' (protocol_test.cpp:
  // the local damping acting on the mean flow loads the walls), the cell's boundary stress is
  // the contact stress itself: only the Love–Weber measure's half-step offset (forces at t,
  // branches and volume at t + Δt) and the dashpot-free spring forces separate the two.
  auto t = shear(*w, Drainage::Drained, 0.02, 10.0);
  const auto sm = t.summary(*w);
  EXPECT_LT(sm.mean_sigma3_error, 0.01);
  EXPECT_LT(sm.max_sigma3_error, 0.03);
  double dq = 0, dp = 0;
  for (const auto& r : t.history()) {
    dq = std::max(dq, std::abs(r.q_lw - r.q) / p0);
    dp = std::max(dp, std::abs(r.p_lw - r.p) / r.p);
    EXPECT_DOUBLE_EQ(r.du, 0.0);
  }
  RecordProperty("max_q_lw_minus_q_over_p0", std::to_string(dq));
  EXPECT_LT(dq, 1e-3);
  EXPECT_LT(dp, 1e-3);
  EXPECT_GT(t.history().back().q, 0.3 * p0);
  // The kinetic stress (fluctuations only) is small beside the contact stress.
  const dem::Measures m = w->measure();
  EXPECT_LT(std::abs(m.kinetic_stress(2, 2)), 1e-3 * p0);
}

TEST(PeriodicRunner, InterruptedTestResumesBitIdentically) {
  for (Drainage d : {Drainage::Undrained, Drainage::Drained}) {
    study::TestSpec spec;
    spec.name = "periodic";
    spec.index = 1;
    spec.specimen.source = study::SpecimenSource::Checkpoint;
    spec.specimen.path = consolidated().path;
    spec.consolidation.p0 = p0;
    spec.shear.drainage = d;
    spec.shear.p0 = p0;
    spec.shear.strain_rate = 10.0;
    spec.shear.final_strain = 0.012;
    spec.snapshot_strains = {0.0, 0.01};
    spec.contact_network = true;
    const fs::path a = temp_dir() / (std::string("straight-") + std::string(to_string(d)));
    const fs::path b = temp_dir() / (std::string("resumed-") + std::string(to_string(d)));
    auto ra = study::run_test(spec, a, {});
    ASSERT_TRUE(ra) << ra.error().message;
    study::RunOptions stop_early;
    stop_early.interrupt_at_strain = 0.005;
    auto rb1 = study::run_test(spec, b, stop_early);
    ASSERT_TRUE(rb1) << rb1.error().message;
    ASSERT_EQ(rb1->status, study::RunOutcome::Status::Interrupted);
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
    EXPECT_EQ(ra->summary.document["numerics"]["boundary"], "periodic");
    // The cell drawn as the "walls" of a snapshot: eight corners of the cell.
    EXPECT_NE(read(b / "snapshots/eps_01.000_walls.vtp").find("NumberOfPoints=\"8\""), std::string::npos);
  }
}

}  // namespace grainlab::triaxial
