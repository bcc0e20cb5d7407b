#pragma once
// The one consolidation loop: every axis of the boundary (walls or cell) under the stress servo
// (control/stress_servo.hpp) to an isotropic target until the stop rule holds (control/
// stop_rules.hpp: every axis within stress_tolerance, the unbalanced ratio below its tolerance,
// contacts present), or the packing has settled on target (SettleWatch), or the void ratio has
// passed a target, or the step cap. It ends with the boundary held and the creep rate measured.
// The specimen preparation (packing) and the triaxial test (triaxial::consolidate) both run it;
// they differ only in the numbers they pass.
#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "control/stress_servo.hpp"
#include "core/expected.hpp"
#include "dem/world.hpp"

namespace grainlab::control {

/// Settings of a consolidation. The defaults are the triaxial test's (SPEC §7); the preparation
/// passes its own check interval, step cap and settle rule (packing::CompactionDef).
struct ConsolidationDef {
  double target_stress = 400e3;        ///< isotropic target [Pa]
  double stress_tolerance = 0.005;     ///< every axis within this relative error [-]
  double unbalanced_tolerance = 1e-3;  ///< ... and the max/mean unbalanced ratio below this [-]
  ServoGains servo;                    ///< relaxation, speed cap, integral part (0: proportional)
  std::uint64_t max_steps = 50'000'000;
  std::uint64_t check_every = 500;     ///< steps between checks (and trace points)
  /// > 0: also stop (not converged) at the first check where the void ratio is at or below this:
  /// a compaction arrested at a target void ratio (for packings that creep, e.g. frictionless).
  double stop_void_ratio = 0;
  /// The settled end (SettleWatch), for packings that never meet the unbalanced criterion (wide
  /// gradings creep at 1e-2–1e-1, docs/specimens.md): done, reported as *not* converged, when
  /// every axis is within stress_tolerance and e has changed by less than settle_e_change over
  /// the last window. The window is settle_window steps or, with settle_window = 0,
  /// settle_inertial_times inertial times d̄·sqrt(ρ/σ_target) of the packing as the phase starts
  /// (0 = no settle rule). Without it such a specimen servos to max_steps with its stresses on
  /// target.
  std::uint64_t settle_window = 0;
  double settle_inertial_times = 100;
  double settle_e_change = 1e-5;
  /// true: the servo sets the boundary moving before the first step; false: the first step runs
  /// with the boundary as the caller left it and the servo acts from its end. The triaxial test
  /// does the first, the preparation's phases the second; each keeps its own, since changing
  /// either would change every specimen it makes.
  bool servo_before_first_step = true;
  /// Set (SIGINT/SIGTERM): the loop ends at its next check with the error "interrupted".
  const std::atomic<bool>* stop = nullptr;
};

/// One check of a consolidation: the boundary stresses, the unbalanced ratio and e.
struct ConsolidationPoint {
  std::uint64_t step = 0;
  double sigma[3] = {0, 0, 0};  ///< boundary stresses [Pa]
  double unbalanced = 0;        ///< max ratio
  double void_ratio = 0;
};

struct ConsolidationReport {
  bool converged = false;              ///< the stop rule held
  bool stopped_at_void_ratio = false;  ///< ended by stop_void_ratio (not converged)
  bool settled = false;                ///< ended by the settle rule (not converged)
  std::uint64_t settle_window = 0;     ///< the window used [steps] (0: no settle rule)
  /// Volumetric creep rate at the end [1/s], compression positive, over the settle window or,
  /// with the rule off, creep_window_inertial_times inertial times (creep_rate): ≈ 0 at rest.
  double creep_rate = 0;
  std::uint64_t creep_steps = 0;  ///< the span it was measured over (< the window: a short phase)
  std::uint64_t steps = 0;
  double max_stress_error = 0;    ///< at the end, relative [-]
  double wall_seconds = 0;
  dem::Measures final;            ///< at the end, the boundary held
  std::vector<ConsolidationPoint> trace;  ///< one point per check
};

/// Called at every check with the steps done and the measures there.
using ConsolidationProgress = std::function<void(std::uint64_t, const dem::Measures&)>;

/// Runs the consolidation. Clears the world's end-of-step hooks (the servo is one while it runs)
/// and leaves the boundary held. Not converged within max_steps is reported, not an error.
Expected<ConsolidationReport> consolidate(dem::World& world, const ConsolidationDef& def,
                                          const ConsolidationProgress& progress = {});

/// The trace point of a check at `steps` with measures `m`.
ConsolidationPoint consolidation_point(std::uint64_t steps, const dem::Measures& m);

}  // namespace grainlab::control
