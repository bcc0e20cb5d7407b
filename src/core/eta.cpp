#include "core/eta.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace grainlab {

std::string format_duration(double s) {
  if (!(s >= 0) || !std::isfinite(s)) return "?";
  const double r = std::round(s);
  if (r < 60) return fmt::format("{:.0f}s", r);
  if (r < 3600) return fmt::format("{:.0f}m{:02.0f}s", std::floor(r / 60), std::fmod(r, 60));
  const double m = std::round(s / 60);
  return fmt::format("{:.0f}h{:02.0f}m", std::floor(m / 60), std::fmod(m, 60));
}

void PhaseEta::update(std::uint64_t step, double elapsed_s, const std::vector<double>& ratios) {
  if (!samples_.empty() && step < samples_.back().step) samples_.clear();
  Sample now{step, {}};
  for (double r : ratios) now.log_ratio.push_back(r > 0 && std::isfinite(r) ? std::log(r) : 0.0);
  samples_.push_back(now);
  bound_s_ = estimate_s_ = -1;
  if (step == 0 || !(elapsed_s > 0)) return;
  const double s_per_step = elapsed_s / static_cast<double>(step);
  bound_s_ = step >= cap_ ? 0.0 : static_cast<double>(cap_ - step) * s_per_step;
  if (samples_.size() < 2) return;
  // The trend: a least-squares slope over the later half of the samples so far, long enough to
  // average out a servo's oscillation, recent enough to follow a change of regime.
  const std::size_t first = (samples_.size() - 1) / 2;
  double steps_left = 0;
  for (std::size_t k = 0; k < now.log_ratio.size(); ++k) {
    if (now.log_ratio[k] <= 0) continue;  // there already
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = first; i < samples_.size(); ++i) {
      if (samples_[i].log_ratio.size() != now.log_ratio.size()) return;
      const double x = static_cast<double>(samples_[i].step), y = samples_[i].log_ratio[k];
      n += 1, sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    const double den = n * sxx - sx * sx;
    if (!(den > 0)) return;
    const double slope = (n * sxy - sx * sy) / den;
    if (!(slope < 0)) return;  // not falling: no estimate
    steps_left = std::max(steps_left, now.log_ratio[k] / -slope);
  }
  estimate_s_ = std::min(bound_s_, steps_left * s_per_step);
}

std::string PhaseEta::text() const {
  if (bound_s_ < 0) return "ETA ?";
  if (estimate_s_ < 0) return fmt::format("ETA ≤ {} (cap; not converging yet)", format_duration(bound_s_));
  return fmt::format("ETA ~{} (cap in {})", format_duration(estimate_s_), format_duration(bound_s_));
}

}  // namespace grainlab
