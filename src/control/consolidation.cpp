#include "control/consolidation.hpp"

#include <chrono>
#include <memory>
#include <utility>

#include "control/stop_rules.hpp"

namespace grainlab::control {

ConsolidationPoint consolidation_point(std::uint64_t steps, const dem::Measures& m) {
  return {steps, {m.boundary_stress.x, m.boundary_stress.y, m.boundary_stress.z}, m.unbalanced_max_ratio, m.void_ratio};
}

namespace {

// The settle window in steps: given, or from inertial times at the target (0: no settle rule).
std::uint64_t settle_window_steps(const dem::World& w, const ConsolidationDef& def) {
  if (def.settle_window > 0) return def.settle_window;
  return def.settle_inertial_times > 0 ? inertial_window_steps(w, def.target_stress, def.settle_inertial_times) : 0;
}

// The end of the phase: the boundary held, the creep rate over the settle window (or the default
// creep window when the rule is off) and the final measures.
void finish(dem::World& w, const ConsolidationDef& def, const StressServo& servo, double e_start,
            ConsolidationReport& rep) {
  w.clear_hooks();
  hold_boundary(w);
  std::vector<std::pair<std::uint64_t, double>> e_trace{{0, e_start}};
  e_trace.reserve(rep.trace.size() + 1);
  for (const auto& pt : rep.trace) e_trace.emplace_back(pt.step, pt.void_ratio);
  const std::uint64_t window = rep.settle_window > 0
                                   ? rep.settle_window
                                   : inertial_window_steps(w, def.target_stress, creep_window_inertial_times);
  const auto creep = creep_rate(e_trace, window, w.time_step());
  rep.creep_rate = creep.per_s;
  rep.creep_steps = creep.steps;
  rep.final = w.measure();
  rep.max_stress_error = servo.max_relative_error(w);
}

}  // namespace

Expected<ConsolidationReport> consolidate(dem::World& world, const ConsolidationDef& def,
                                          const ConsolidationProgress& progress) {
  if (!(def.target_stress > 0)) return make_error("target stress must be > 0 Pa, got {}", def.target_stress);
  if (def.check_every == 0) return make_error("check_every must be >= 1");
  const auto t0 = std::chrono::steady_clock::now();
  // The servo runs as an end-of-step hook, so that a check interval is one World::step call.
  world.clear_hooks();
  auto servo_state = std::make_shared<StressServo>(StressServo::isotropic(def.target_stress, def.servo));
  const StressServo& servo = *servo_state;
  world.add_end_of_step_hook([servo_state](dem::World& w) { servo_state->apply(w); });
  if (def.servo_before_first_step) servo_state->apply(world);
  ConsolidationReport rep;
  rep.settle_window = settle_window_steps(world, def);
  const double e_start = world.measure().void_ratio;
  SettleWatch settle(rep.settle_window, def.settle_e_change, e_start);
  const StopRule rule{def.stress_tolerance, def.unbalanced_tolerance, true};
  while (rep.steps < def.max_steps) {
    if (def.stop && def.stop->load()) {
      world.clear_hooks();
      return make_error("interrupted");
    }
    if (auto r = world.step(def.check_every); !r) {
      world.clear_hooks();
      return r.error();
    }
    rep.steps += def.check_every;
    const dem::Measures m = world.measure();
    rep.trace.push_back(consolidation_point(rep.steps, m));
    if (progress) progress(rep.steps, m);
    const double stress_error = servo.max_relative_error(world);
    if (rule.met(stress_error, m)) {
      rep.converged = true;
      break;
    }
    if (def.stop_void_ratio > 0 && m.void_ratio <= def.stop_void_ratio) {
      rep.stopped_at_void_ratio = true;
      break;
    }
    if (settle.settled(rep.steps, m.void_ratio, stress_error < def.stress_tolerance)) {
      rep.settled = true;
      break;
    }
  }
  finish(world, def, servo, e_start, rep);
  rep.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace grainlab::control
