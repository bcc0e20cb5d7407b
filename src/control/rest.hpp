#pragma once
// The boundary held still: relaxation with the boundary fixed until the unbalanced ratio is low,
// and the rest check (docs/specimens.md §5, §7): a specimen held at constant volume for some
// inertial times, its stress loss measured, optionally at a lowered damping. The preparation
// (packing) and the test runner (study) both use them.
#include <cstdint>

#include "core/expected.hpp"
#include "dem/world.hpp"

namespace grainlab::control {

/// Cycles with fixed walls until unbalanced_max_ratio < tolerance (with contacts present) or
/// max_steps. Returns the steps taken and the last ratio.
struct RelaxReport {
  std::uint64_t steps = 0;
  double unbalanced = 0;
  bool converged = false;
};
Expected<RelaxReport> relax_fixed_walls(dem::World& world, double tolerance, std::uint64_t max_steps,
                                        std::uint64_t check_every);

/// Is a specimen at rest? A copy of it is run for `inertial_times` inertial times d̄·sqrt(ρ/p′)
/// with its walls held still — the constant volume an undrained test starts from — and the mean
/// wall stress is compared (docs/specimens.md §7). A packing in equilibrium keeps its stress; one
/// whose contacts keep sliding at the Coulomb limit loses part of it (Table 2 test 4's specimen:
/// 13 % in 12.6 t_i). The specimen itself is not touched.
struct RestCheck {
  double inertial_times = 0;
  std::uint64_t steps = 0;
  double p_start = 0, p_end = 0;            ///< mean wall stress at the start and end [Pa]
  double relaxation = 0;                    ///< (p_start − p_end)/p_start [-]
  double sliding_start = 0, sliding_end = 0;  ///< Measures::sliding_fraction [-]
  double wall_seconds = 0;
};
Expected<RestCheck> check_rest_at_constant_volume(const dem::World& specimen, double inertial_times);
/// The same hold, on the world itself: its hooks are cleared and its walls stopped, and it is
/// left in the held state.
Expected<RestCheck> hold_at_constant_volume(dem::World& world, double inertial_times);
/// Relaxation at constant volume (docs/specimens.md §7): the hold of hold_at_constant_volume with
/// the local damping lowered to `damping` for its duration (then restored). A specimen that is
/// not at rest — contacts still sliding, p′ falling at constant volume — reaches the state it is
/// collapsing towards in fewer steps than under the study's α = 0.628, which only slows the
/// collapse (Table 2 test 4: 5.5 % of p′ lost in 10 t_i at α = 0.1 against 2.3 % at 0.628, the
/// same at Δt/4). The caller re-consolidates to p0′ afterwards. A specimen at rest is unchanged.
Expected<RestCheck> relax_at_constant_volume(dem::World& world, double inertial_times, double damping);

}  // namespace grainlab::control
