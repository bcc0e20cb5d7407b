#pragma once
// The preparation's servo numbers (CompactionDef, for control::consolidate), random clouds drawn
// from a grading, and a dense confined assembly for the demo and the benchmark: a cloud grown to
// near the target stress (control::grow_to_stress), then consolidated by the stress servo (the
// six walls or the periodic cell). The study's full preparation (packing/specimen.hpp) builds on
// the same pieces.
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "core/expected.hpp"
#include "control/consolidation.hpp"
#include "dem/world.hpp"
#include "grading/grading.hpp"

namespace grainlab::packing {

/// The preparation's servo phases: the one consolidation loop (control::consolidate) with the
/// preparation's own numbers, set here once: a check every 200 steps, a cap of 5 M steps, no
/// settle rule unless asked for (settle_e_change 1e-4 when it is), a proportional servo, and the
/// first step run with the boundary as the phase finds it. They are what every specimen has been
/// made with, so they stay (the triaxial consolidation's are control::ConsolidationDef's).
struct CompactionDef : control::ConsolidationDef {
  CompactionDef() {
    check_every = 200;
    max_steps = 5'000'000;
    settle_inertial_times = 0;
    settle_e_change = 1e-4;
    servo_before_first_step = false;
    servo.integral_steps = 0;
  }
};

using CompactionReport = control::ConsolidationReport;

/// N spheres drawn from a grading (by number, seeded), placed at random without overlap in a
/// cube [0, L]³ whose size gives the requested solid fraction.
struct RandomCloud {
  std::vector<double> radii;    ///< [m]
  std::vector<Vec3> centres;    ///< [m]
  dem::WallBox box;
  double max_passing_error = 0;  ///< of the drawn set against the grading (fraction)
};
Expected<RandomCloud> random_cloud(const grading::FamilyDef& grading, std::size_t spheres,
                                   std::uint64_t seed, double solid_fraction);
Expected<RandomCloud> random_cloud(const grading::GradingCurve& curve, std::size_t spheres,
                                   std::uint64_t seed, double solid_fraction);


/// A dense, confined assembly: N spheres drawn from a grading, placed at random at a low solid
/// fraction in a cube, grown to near the target stress, then brought to it by the wall servo.
/// With prep_friction < the law's μ the assembly is compacted with that friction and the law's μ
/// is restored before the final servo phase (friction-adjusted compaction, denser).
struct DenseAssemblyDef {
  grading::FamilyDef grading;        ///< e.g. log-linear d50 = 0.9 mm, Cu = 1.1
  std::size_t spheres = 2429;
  double initial_solid_fraction = 0.30;
  double density = 2500.0;           ///< [kg/m³]
  dem::WorldDef world;               ///< contact laws, damping, threads, ...
  CompactionDef compaction;
  double prep_friction = -1;         ///< μ during growth; < 0 = the particle law's own μ
  /// Scale the jammed scene back after growth so that the spheres have the drawn sizes (d50).
  /// Without it, growth leaves d50 larger than drawn (by ≈ 1.3 from a solid fraction of 0.3).
  bool restore_drawn_sizes = false;
  std::uint64_t seed = 1;
};

struct DenseAssembly {
  dem::World world;
  CompactionReport compaction;
};

Expected<DenseAssembly> build_dense_assembly(const DenseAssemblyDef& def,
    const std::function<void(std::uint64_t, const dem::Measures&)>& progress = {});

}  // namespace grainlab::packing
