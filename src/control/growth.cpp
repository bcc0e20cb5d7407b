#include "control/growth.hpp"

#include <algorithm>
#include <cmath>

#include "control/stop_rules.hpp"
#include "control/stress_servo.hpp"

namespace grainlab::control {

Expected<std::uint64_t> grow_to_stress(dem::World& world, const GrowthDef& def) {
  if (!(def.target_stress > 0)) return make_error("growth target stress must be > 0 Pa, got {}", def.target_stress);
  if (!(def.inertial_number >= 0)) return make_error("growth inertial number must be ≥ 0, got {}", def.inertial_number);
  const dem::ContactLaw& law = world.def().particle_law;
  // Effective density (density scaling included): growth keeps it, as masses follow the radii.
  const auto [r_mean0, rho] = dem::mean_size_and_density(world);
  double r_mean = r_mean0;
  // Relative radius change per step at the inertial-number cap: g = I·Δt·sqrt(σ/ρ)/d̄.
  auto quasi_static_rate = [&] {
    return def.inertial_number * world.time_step() * std::sqrt(def.target_stress / rho) / (2.0 * r_mean);
  };
  double gain = 0;  // relative growth per unit relative stress error; 0 = no estimate yet
  double cap = def.max_rate;
  std::uint64_t steps = 0;
  for (; steps < def.max_steps; ++steps) {
    const Vec3 bs = boundary_stress(world);
    const double sigma = (bs.x + bs.y + bs.z) / 3.0;
    const double err = (def.target_stress - sigma) / def.target_stress;
    if (steps % def.check_every == 0) {
      if (def.stop && def.stop->load()) return make_error("interrupted");
      const dem::Measures m = world.measure();
      // The stop rule of the servo phases on the mean stress, without their demand for contacts
      // (the growth has never made it: its stress is the spheres pressed on the walls).
      if (steps > 0 && StopRule{def.tolerance, def.unbalanced_tolerance, false}.met(std::abs(err), m)) break;
      if (def.stop_void_ratio > 0 && m.void_ratio <= def.stop_void_ratio) break;
      if (sigma > 0.1 * def.target_stress && m.mean_contact_force > 0) {
        // The mean overlap at the target stress: the mean contact force scaled to it, through the
        // law (linear: F/k_n; Hertz: its δ(F) for a pair of mean-radius spheres, R* = r̄/2).
        const double overlap_at_target =
            dem::overlap_at_force(law, m.mean_contact_force * def.target_stress / sigma, 0.5 * r_mean);
        gain = def.relaxation * overlap_at_target / (2.0 * r_mean);
      } else {
        gain = 0;
      }
      cap = def.inertial_number > 0 ? std::min(def.max_rate, quasi_static_rate()) : def.max_rate;
    }
    const double rate = gain > 0 ? std::clamp(gain * err, -cap, cap) : std::clamp(cap * err, -cap, cap);
    if (auto r = world.scale_radii(1.0 + rate); !r) return r.error();
    r_mean *= 1.0 + rate;
    if (auto r = world.step(); !r) return r.error();
  }
  return steps;
}

}  // namespace grainlab::control
