#include "control/stop_rules.hpp"

#include <cmath>

namespace grainlab::control {

std::uint64_t inertial_window_steps(const dem::World& w, double stress, double inertial_times) {
  return static_cast<std::uint64_t>(std::ceil(inertial_times * dem::inertial_time(w, stress) / w.time_step()));
}

CreepRate creep_rate(std::span<const std::pair<std::uint64_t, double>> trace, std::uint64_t window, double time_step) {
  if (trace.size() < 2 || !(time_step > 0)) return {};
  const auto& [s1, e1] = trace.back();
  std::size_t k = trace.size() - 1;
  while (k > 0 && s1 - trace[k].first < window) --k;
  const auto& [s0, e0] = trace[k];
  if (s1 == s0) return {};
  return {-(e1 - e0) / ((1 + e0) * static_cast<double>(s1 - s0) * time_step), s1 - s0};
}

}  // namespace grainlab::control
