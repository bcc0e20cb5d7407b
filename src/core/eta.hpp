#pragma once
// The time left in a phase that runs until its measures reach their goals or a step cap (a
// servo compaction, a consolidation). Two figures, because a converging servo gives no exact
// one: a bound (the steps left to the cap at the phase's own seconds per step so far) and,
// while every measure is falling towards its goal, an estimate from that trend (the log of a
// servo's error falls about linearly with steps). The caller passes the elapsed seconds, so that
// the estimate is a pure function of what it was shown (and testable without a clock).
#include <cstdint>
#include <string>
#include <vector>

namespace grainlab {

/// "4m05s", "1h02m", "12s": a duration for a progress line; "?" if negative or not finite.
std::string format_duration(double seconds);

class PhaseEta {
 public:
  explicit PhaseEta(std::uint64_t cap_steps) : cap_(cap_steps) {}

  /// One sample: `step` and `elapsed_s` counted from the phase start; `ratios`: for each
  /// measure, how far it is from its goal as measure / goal (≤ 1: there). A step below the last
  /// one starts a new phase (a second consolidation through the same callback).
  void update(std::uint64_t step, double elapsed_s, const std::vector<double>& ratios);

  /// Seconds to the step cap at the rate so far; < 0 before a rate is known.
  double bound_s() const { return bound_s_; }
  /// Seconds until every measure reaches its goal at its trend so far, never above the bound;
  /// < 0 while some measure is not falling (a least-squares slope of its log over the later half
  /// of the samples) or before two samples.
  double estimate_s() const { return estimate_s_; }
  /// "ETA ~1m20s (cap in 4m10s)", "ETA ≤ 4m10s (cap; not converging yet)" or "ETA ?".
  std::string text() const;

 private:
  struct Sample {
    std::uint64_t step;
    std::vector<double> log_ratio;
  };
  std::uint64_t cap_;
  std::vector<Sample> samples_;
  double bound_s_ = -1, estimate_s_ = -1;
};

}  // namespace grainlab
