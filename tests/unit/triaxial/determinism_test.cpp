// Whole triaxial tests are bit-identical at any thread count in deterministic mode: the path of
// `grainlab triaxial` (study::run_test on a saved specimen: re-consolidation at the specimen's
// thread count, then the shear at the test's), for CIUC and CIDC, at 1 and 2 threads, and across
// an interruption resumed at the other thread count. The specimen re-sorts its particles at every
// second neighbour rebuild, so every shear crosses rebuilds and re-sorts; a change in their
// schedule changes the summation order and so the last bits (docs/dem.md, Reproducibility).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "support/scratch.hpp"
#include "packing/servo_compaction.hpp"
#include "study/runner.hpp"
#include "triaxial/protocol.hpp"
#include "support/laws.hpp"

namespace grainlab::triaxial {
namespace {
namespace fs = std::filesystem;

constexpr double p0 = 400e3;

// The process's scratch folder, removed at exit (tests/support/scratch.hpp).
fs::path temp_dir() { return test::scratch_dir("triaxial-threads-test"); }

// 300 spheres (Cu = 1.5, d50 = 0.9 mm), study laws, compacted and consolidated to p0' at one
// thread (as study specimens are prepared), re-sorted at every second rebuild.
const fs::path& specimen() {
  static const fs::path path = [] {
    packing::DenseAssemblyDef d;
    d.grading.d50_m = 0.9e-3;
    d.grading.cu = 1.5;
    d.spheres = 300;
    d.seed = 7;
    d.world.particle_law = test::linear_law(3.0e7, 1.0e7, 0.453);
    d.world.wall_law = test::linear_law(3.0e7, 1.0e7, 0.0);
    d.world.local_damping = 0.628;
    d.world.threads = 1;
    d.world.resort_every = 2;
    d.compaction.target_stress = 100e3;
    d.compaction.stress_tolerance = 0.05;
    d.compaction.unbalanced_tolerance = 0.1;
    d.compaction.max_steps = 20000;
    auto a = packing::build_dense_assembly(d);
    EXPECT_TRUE(a) << (a ? "" : a.error().message);
    ConsolidationDef c;
    c.p0 = p0;
    c.unbalanced_tolerance = 1e-2;
    auto rep = consolidate(a->world, c);
    EXPECT_TRUE(rep) << (rep ? "" : rep.error().message);
    fs::path p = temp_dir() / "specimen.ckpt";
    EXPECT_TRUE(a->world.save_checkpoint(p));
    return p;
  }();
  return path;
}

study::TestSpec spec(Drainage d, int threads) {
  study::TestSpec s;
  s.name = "det";
  s.index = 1;
  s.specimen.source = study::SpecimenSource::Checkpoint;
  s.specimen.path = specimen();
  s.consolidation.p0 = p0;
  s.consolidation.unbalanced_tolerance = 1e-2;
  s.consolidation.rest_check_inertial_times = 0;  // not what is tested here; saves its steps
  s.shear.drainage = d;
  s.shear.p0 = p0;
  s.shear.strain_rate = 10.0;
  s.shear.final_strain = 0.02;
  s.shear.output_interval = 5e-4;
  s.snapshot_strains = {};
  s.threads = threads;
  return s;
}

std::string read(const fs::path& p) {
  std::ifstream i(p);
  std::stringstream s;
  s << i.rdbuf();
  return s.str();
}

TEST(TriaxialDeterminism, WholeTestsAreIdenticalAtOneAndTwoThreadsAndAcrossAResume) {
  for (Drainage d : {Drainage::Undrained, Drainage::Drained}) {
    const std::string name(to_string(d));
    const fs::path one = temp_dir() / (name + "-1"), two = temp_dir() / (name + "-2"),
                   resumed = temp_dir() / (name + "-resumed");
    auto r1 = study::run_test(spec(d, 1), one, {});
    ASSERT_TRUE(r1) << r1.error().message;
    ASSERT_EQ(r1->status, study::RunOutcome::Status::Finished);
    // The shear crosses neighbour rebuilds and re-sorts (the specimen re-sorts every second).
    std::cout << name << ": " << r1->shear_pair_rebuilds << " rebuilds, " << r1->shear_resorts << " re-sorts in the shear\n";
    EXPECT_GE(r1->shear_pair_rebuilds, 4u) << name;
    EXPECT_GE(r1->shear_resorts, 2u) << name;
    auto r2 = study::run_test(spec(d, 2), two, {});
    ASSERT_TRUE(r2) << r2.error().message;
    ASSERT_EQ(r2->status, study::RunOutcome::Status::Finished);
    EXPECT_EQ(r1->shear_pair_rebuilds, r2->shear_pair_rebuilds) << name;
    EXPECT_EQ(r1->shear_resorts, r2->shear_resorts) << name;
    EXPECT_EQ(r1->final_state_hash, r2->final_state_hash) << name;
    const std::string history = read(one / "history.csv");
    EXPECT_EQ(std::count(history.begin(), history.end(), '\n'), 42) << name;  // header + rows 0, 0.05 %, ..., 2 %
    EXPECT_EQ(history, read(two / "history.csv")) << name;

    // Interrupted half-way at one thread count, resumed at the other: the same test again.
    const int first = d == Drainage::Undrained ? 2 : 1, second = 3 - first;
    study::RunOptions stop;
    stop.interrupt_at_strain = 0.01;
    auto ra = study::run_test(spec(d, first), resumed, stop);
    ASSERT_TRUE(ra) << ra.error().message;
    ASSERT_EQ(ra->status, study::RunOutcome::Status::Interrupted);
    study::RunOptions resume;
    resume.resume = true;
    auto rb = study::run_test(spec(d, second), resumed, resume);
    ASSERT_TRUE(rb) << rb.error().message;
    ASSERT_EQ(rb->status, study::RunOutcome::Status::Finished);
    EXPECT_GE(rb->shear_resorts, 1u) << name << ": the resumed half re-sorts too";
    EXPECT_EQ(r1->final_state_hash, rb->final_state_hash) << name << ", " << first << " then " << second << " threads";
    EXPECT_EQ(history, read(resumed / "history.csv")) << name << ", " << first << " then " << second << " threads";
  }
}

}  // namespace
}  // namespace grainlab::triaxial
