#pragma once
// The parameter space of a calibration: named parameters with bounds, optionally on a log scale.
// The optimiser works in the unit cube [0, 1]^n; each coordinate maps to a parameter by
//   linear: x = lo + u·(hi − lo)
//   log:    x = exp(ln lo + u·(ln hi − ln lo))   (lo > 0)
// so that a step of 0.1 in u is 10 % of the range (linear) or of the decades (log) whatever the
// parameter's unit. docs/calibration.md.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/expected.hpp"

namespace grainlab::calibration {

struct ParameterDef {
  std::string name;                 ///< e.g. "mu", "kn_N_per_m"
  double lo = 0, hi = 1;            ///< bounds (physical units), lo < hi
  bool log = false;                 ///< optimise log(x) (needs lo > 0)
  std::optional<double> start;      ///< first point; empty: the middle of the (log) range
  std::string origin;               ///< where it was defined ("calib.toml:12"), for messages
};

struct ParameterSpace {
  std::vector<ParameterDef> params;

  std::size_t size() const { return params.size(); }
  /// Every bound finite, lo < hi, lo > 0 when log, start inside [lo, hi], names unique and
  /// non-empty. Errors name the parameter and where it was defined.
  Expected<void> validate() const;
  /// Physical value of unit coordinate u (clamped to [0, 1]) of parameter k.
  double from_unit(std::size_t k, double u) const;
  /// Unit coordinate of a physical value (not clamped).
  double to_unit(std::size_t k, double x) const;
  std::vector<double> from_unit(std::span<const double> u) const;
  std::vector<double> to_unit(std::span<const double> x) const;
  /// The start point in unit coordinates.
  std::vector<double> start_unit() const;
  std::vector<std::string> names() const;
  /// Index of a parameter by name, or -1.
  int find(const std::string& name) const;
};

}  // namespace grainlab::calibration
