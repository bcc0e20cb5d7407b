#pragma once
// The growth to stress: every radius grown by one common factor per step, the boundary held,
// until the boundary stress reaches a target (control/stop_rules.hpp's rule on the mean stress).
// The specimen preparation (packing) and the study runner's built specimens use it.
#include <atomic>
#include <cstdint>

#include "core/expected.hpp"
#include "dem/world.hpp"

namespace grainlab::control {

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


}  // namespace grainlab::control
