#include "control/rest.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "control/stop_rules.hpp"
#include "control/stress_servo.hpp"

namespace grainlab::control {

Expected<RelaxReport> relax_fixed_walls(dem::World& world, double tolerance, std::uint64_t max_steps,
                                        std::uint64_t check_every) {
  RelaxReport rep;
  hold_boundary(world);
  while (rep.steps < max_steps) {
    if (auto r = world.step(check_every); !r) return r.error();
    rep.steps += check_every;
    const auto m = world.measure();
    rep.unbalanced = m.unbalanced_max_ratio;
    if (StopRule{.unbalanced_tolerance = tolerance}.balanced(m)) {  // no stress target: the boundary is held
      rep.converged = true;
      break;
    }
    // No load-bearing network (e_pre looser than jamming): nothing to equilibrate with the
    // walls fixed; the servo will close the box.
    if (rep.steps >= 2000 && m.coordination_no_rattlers < 1.0) break;
  }
  return rep;
}

Expected<RestCheck> hold_at_constant_volume(dem::World& w, double inertial_times) {
  if (!(inertial_times > 0) || !std::isfinite(inertial_times))
    return make_error("rest check: inertial_times must be > 0, got {}", inertial_times);
  const auto t0 = std::chrono::steady_clock::now();
  w.clear_hooks();  // the caller's servos: the walls stay where they are
  hold_boundary(w);
  auto mean_wall_stress = [](const dem::Measures& m) { return (m.boundary_stress.x + m.boundary_stress.y + m.boundary_stress.z) / 3.0; };
  const dem::Measures m0 = w.measure();
  RestCheck r;
  r.inertial_times = inertial_times;
  r.p_start = mean_wall_stress(m0);
  if (!(r.p_start > 0)) return make_error("rest check: the specimen carries no stress (p = {} Pa)", r.p_start);
  r.sliding_start = m0.sliding_fraction;
  r.steps = std::max<std::uint64_t>(1, inertial_window_steps(w, r.p_start, inertial_times));
  if (auto s = w.step(r.steps); !s) return s.error();
  const dem::Measures m1 = w.measure();
  r.p_end = mean_wall_stress(m1);
  r.relaxation = (r.p_start - r.p_end) / r.p_start;
  r.sliding_end = m1.sliding_fraction;
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

Expected<RestCheck> check_rest_at_constant_volume(const dem::World& specimen, double inertial_times) {
  dem::World w = specimen;  // a copy: the specimen itself is not touched
  return hold_at_constant_volume(w, inertial_times);
}

Expected<RestCheck> relax_at_constant_volume(dem::World& w, double inertial_times, double damping) {
  const double alpha = w.def().local_damping;
  if (auto r = w.set_local_damping(damping); !r) return make_error("relaxation: {}", r.error().message);
  auto held = hold_at_constant_volume(w, inertial_times);
  if (auto r = w.set_local_damping(alpha); !r) return r.error();
  return held;
}

}  // namespace grainlab::control
