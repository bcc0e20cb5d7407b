#pragma once
// Compress a sphere cloud to an isotropic target stress with its boundary under the stress servo
// (control::StressServo: the six walls or the periodic cell), and build a dense confined assembly from a grading for the demo and
// the benchmark. The study's full preparation (radius expansion to a target void ratio, then
// consolidation) builds on the same pieces.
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

/// Grows all radii by one common factor per step, with fixed walls, driven by the stress error
/// (YADE's "internal compaction"; radii shrink when the stress is above the target). The growth
/// per step is a stiffness-based estimate, like the wall servo's: with linear springs the mean
/// wall stress is proportional to the mean overlap δ̄ = F̄/k_n, and a relative radius change g
/// changes overlaps by about 2·g·r̄, so g = relaxation · err · δ̄_target / (2 r̄), err the relative
/// stress error and δ̄_target the overlap at the target stress (from the measured mean contact
/// force scaled to the target); used once the stress exceeds 10 % of the target.
///
/// Optionally (inertial_number > 0) the growth is slowed to a quasi-static rate: the rate is
/// capped so that the inertial number of the growth,
/// I = ε̇·d̄·sqrt(ρ/σ_target) (ε̇ = g/Δt the strain rate of the radii, d̄ the mean diameter), stays
/// below `inertial_number`. It matters at low stress, where the stiffness ratio k_n/(σ d) is large:
/// at max_rate a frictionless 1000-sphere cloud reaches 10 kPa by impacts at φ = 0.46 (and 200
/// spheres at φ = 0.40), far from jamming; capped at I = 1e-3 (from φ = 0.45 on) it reaches it at
/// φ = 0.57. At
/// 400 kPa it makes no difference that matters (docs/specimens.md §3) and costs steps, so it is off
/// by default. Either way the stress at the end of the growth is partly dynamic: with the walls
/// and radii then held it relaxes, and the wall servo that follows does the last compaction.
/// Uniform growth moves every sphere at once, so it compacts a loose cloud much faster than walls
/// moving across it. Stops when the mean wall stress is within `tolerance` of the target and, if
/// unbalanced_tolerance > 0, the unbalanced ratio (max/mean) is below it; or, if
/// stop_void_ratio > 0, as soon as the void ratio is at or below it (a growth arrested where it
/// passes a target void ratio, below the target stress).
struct GrowthDef {
  double target_stress = 400e3;  ///< [Pa]
  double max_rate = 2e-5;        ///< largest relative radius change per step [-]
  double inertial_number = 0;    ///< > 0: largest inertial number of the growth [-]; 0: no cap
  double relaxation = 0.1;       ///< fraction of the estimated correction taken per step [-]
  double tolerance = 0.05;       ///< stop when |σ_mean − σ_target| < tolerance·σ_target
  double unbalanced_tolerance = 0;  ///< ... and the max/mean unbalanced ratio below this (0: not checked)
  std::uint64_t check_every = 100;  ///< steps between estimates of δ̄ and convergence checks
  std::uint64_t max_steps = 2'000'000;
  double stop_void_ratio = 0;       ///< > 0: stop at the first check where e ≤ this [-]
  const std::atomic<bool>* stop = nullptr;  ///< set: the growth ends at its next check, "interrupted"
};
Expected<std::uint64_t> grow_to_stress(dem::World& world, const GrowthDef& def);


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
