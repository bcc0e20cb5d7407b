#pragma once
// When a servo phase is done, and how still the packing is when it ends: the stop rule of every
// servo phase (equilibrium on target), the settled end (SettleWatch) for packings that never
// reach it, and the creep rate every phase reports. The consolidation loop (control/
// consolidation.hpp), the growth to stress (control/growth.hpp) and the holds of control/rest.hpp
// judge by these.
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>

#include "dem/world.hpp"

namespace grainlab::control {

/// `inertial_times` inertial times (dem::inertial_time) at `stress` in whole steps of the world's
/// Δt (rounded up): how long the settle watch, the creep measure and the rest check look.
std::uint64_t inertial_window_steps(const dem::World& w, double stress, double inertial_times);

/// Equilibrium on target (SPEC §7): the stress error within `stress_tolerance`, the unbalanced
/// ratio (SPEC §5 max ratio) below `unbalanced_tolerance` and, where `require_contacts`, a
/// sphere–sphere contact network at all. The servo phases require it (a box servoing through
/// empty space has no unbalanced force and would read as balanced); the growth to stress never
/// has (its stress comes from the spheres pressed against the walls) and keeps it so.
struct StopRule {
  double stress_tolerance = 0.005;
  double unbalanced_tolerance = 1e-3;  ///< ≤ 0: not checked
  bool require_contacts = true;
  /// stress_error: a relative error ≥ 0 (the caller picks worst axis or mean).
  bool met(double stress_error, const dem::Measures& m) const {
    return stress_error < stress_tolerance && balanced(m);
  }
  /// The unbalanced and contact parts alone (a phase with no stress target).
  bool balanced(const dem::Measures& m) const {
    return (unbalanced_tolerance <= 0 || m.unbalanced_max_ratio < unbalanced_tolerance) &&
           (!require_contacts || m.contacts > 0);
  }
};

/// The "settled" end of a servo phase that never meets the unbalanced criterion (SPEC §5 max
/// ratio): a packing held on target whose void ratio has changed by less than `e_change` over
/// the last `window` steps. Used by the consolidations as a documented alternative to running
/// to the step cap; a settled end is always reported as not converged.
class SettleWatch {
 public:
  /// window = 0: never settles.
  SettleWatch(std::uint64_t window, double e_change, double e_start)
      : window_(window), e_change_(e_change), e_window_(e_start) {}
  /// Called at every check with the steps done so far, the current e and whether every axis is
  /// within its stress tolerance; true when the packing has settled.
  bool settled(std::uint64_t steps, double void_ratio, bool on_target) {
    if (window_ == 0 || steps - start_ < window_) return false;
    if (on_target && std::abs(void_ratio - e_window_) < e_change_) return true;
    start_ = steps;
    e_window_ = void_ratio;
    return false;
  }

 private:
  std::uint64_t window_ = 0;
  double e_change_ = 0;
  double e_window_ = 0;
  std::uint64_t start_ = 0;
};

/// Volumetric creep rate of a servo phase [1/s], compression positive: −Δe/((1 + e)·Δt) between
/// the last point of `trace` (steps, e) and the point at least `window` steps before it (or the
/// first point: then `steps` < window and the rate includes how the phase began), with
/// Δt = steps·time_step. 0 with fewer than two points. It says whether a packing held at its
/// stress is at rest, whatever the unbalanced ratio reads. The servo phases measure it over their
/// settle window, or over creep_window_inertial_times when their settle rule is off.
inline constexpr double creep_window_inertial_times = 100;
struct CreepRate {
  double per_s = 0;
  std::uint64_t steps = 0;  ///< the span it was measured over
};
CreepRate creep_rate(std::span<const std::pair<std::uint64_t, double>> trace, std::uint64_t window, double time_step);

}  // namespace grainlab::control
