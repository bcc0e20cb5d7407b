#pragma once
// Grading (particle size distribution) curves, SPEC §2.
//
// A GradingCurve is "fraction passing by mass" P(d) ∈ [0, 1], non-decreasing in d, given at
// points (d_i, P_i) and interpolated linearly in log(d) between them (the usual sieve-curve
// convention, and the one SPEC §2 prescribes for d_x). P = 0 below the first point and 1 above
// the last; the first point has P = 0 and the last P = 1 (checked when a curve is built).
// Diameters are in metres everywhere in this API.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/expected.hpp"

namespace grainlab::grading {

/// Characteristic sizes of a grading [m] and the coefficients derived from them.
struct Characteristics {
  double d10 = 0, d30 = 0, d50 = 0, d60 = 0;  ///< [m]
  double cu = 0;                               ///< d60 / d10
  double cc = 0;                               ///< d30² / (d10 · d60)
  double d_min = 0, d_max = 0;                 ///< smallest / largest size of the curve or set [m]
};

/// The characteristic sizes as `grainlab grading --json` writes them (sizes in mm: d10_mm, d30_mm,
/// d50_mm, d60_mm, cu, cc, d_min_mm, d_max_mm).
nlohmann::json to_json(const Characteristics& c);

class GradingCurve {
 public:
  /// Builds a curve from points. Sizes [m] must be > 0 and strictly increasing (a table given
  /// coarse to fine is reversed first); P non-decreasing in d, in [0, 1], first 0 and last 1
  /// (within 1e-9). Errors name the point (0-based index) and what was expected.
  static Expected<GradingCurve> from_points(std::vector<double> d_m, std::vector<double> passing,
                                            std::string description = {});

  const std::vector<double>& diameters() const { return d_; }  ///< [m], increasing
  const std::vector<double>& passing() const { return p_; }    ///< fractions, non-decreasing
  const std::string& description() const { return description_; }
  void set_description(std::string s) { description_ = std::move(s); }

  double d_min() const { return d_.front(); }
  double d_max() const { return d_.back(); }

  /// P(d): fraction passing by mass; 0 for d ≤ d_min, 1 for d ≥ d_max.
  double passing_at(double d_m) const;
  /// d_x for x = fraction ∈ [0, 1]: the smallest d with P(d) = x, linear in log(d).
  double diameter_at(double fraction) const;
  /// d10, d30, d50, d60, Cu, Cc of the curve.
  Characteristics characteristics() const;
  /// The same curve with extra nodes at the sizes [m] inside (d_min, d_max), e.g. a sieve
  /// series for a table; P there is interpolated, so the curve itself does not change.
  GradingCurve with_points_at(const std::vector<double>& sizes_m) const;

 private:
  std::vector<double> d_, p_;
  std::string description_;
};

// ---- Parametric families ------------------------------------------------------------------

enum class Family {
  LogLinear,  ///< uniform in log(d) by mass between d_min = d50/Cu and d_max = d50·Cu
  Lognormal,  ///< log(d) normal by mass, truncated (default at ±3σ) and renormalised
};

/// "log-linear" (also "loglinear", "log_linear") or "lognormal" (also "log-normal").
Expected<Family> parse_family(std::string_view name);
std::string_view family_name(Family f);

struct FamilyDef {
  Family family = Family::LogLinear;
  double d50_m = 0.9e-3;  ///< target median size by mass [m]
  double cu = 2.5;        ///< target d60/d10 (≥ 1)
  /// Lognormal only: truncation sizes [m]. Where one is absent the tail is cut at 3σ. The
  /// parameters (μ, σ) are solved so that the truncated, renormalised curve has exactly the
  /// requested d50 and Cu.
  std::optional<double> d_min_m, d_max_m;
  int points = 121;  ///< tabulation points of the lognormal (d10..d60 are added exactly)
  [[nodiscard]] Expected<void> validate() const;
};

/// The curve of a family: log-linear exactly (its nodes at the ends), lognormal tabulated in
/// z = (ln d − μ)/σ with d10, d30, d50, d60 as exact nodes, so d_x of the result are exact.
Expected<GradingCurve> make_grading(const FamilyDef& def);

/// Standard normal CDF and its inverse (|error| < 1e-14 after refinement).
double normal_cdf(double z);
double normal_quantile(double p);

// ---- Sieve tables (CSV) -------------------------------------------------------------------

/// Reads a sieve table: a header line naming a size column `<d|diameter|size|sieve|sieve_size|
/// grain_size|particle_size>_<m|mm|um>` and a passing column `<fraction|percent>_passing`
/// (also `passing_<fraction|percent>`, `*_finer`), then one row per sieve. Other columns are
/// ignored; '#' lines and blank lines are skipped. Rows may go fine→coarse or coarse→fine.
/// Every error names the source, the line, and the column (number and name).
Expected<GradingCurve> parse_sieve_csv(std::string_view text, std::string_view source_name);
Expected<GradingCurve> read_sieve_csv(const std::filesystem::path& path);

/// The curve as CSV `diameter_mm,passing_percent` (readable by parse_sieve_csv).
std::string curve_to_csv(const GradingCurve& curve);

// ---- Sets of diameters (specimens) --------------------------------------------------------

/// The mass-based curve of a set of spheres (mass ∝ d³): distinct diameters [m], increasing,
/// and the fraction of mass in spheres with diameter ≤ d (so the last value is 1).
struct RealisedCurve {
  std::vector<double> d_m;
  std::vector<double> passing;
};
RealisedCurve realised_curve(std::span<const double> diameters_m);

/// d10..d60, Cu, Cc of a set by mass. The step curve is read at the mid-point of each jump
/// (plotting position (C_{i−1} + C_i)/2 at d_i), interpolated in log(d) and clamped to the
/// smallest/largest sphere; a monodisperse set gives d_x = d and Cu = Cc = 1. Empty set: zeros.
Characteristics realised_characteristics(std::span<const double> diameters_m);

/// max over d of |P_set(d) − P_target(d)| (the set's step curve against the target): the
/// mass-based Kolmogorov–Smirnov distance, in fraction passing.
double max_passing_difference(const GradingCurve& target, std::span<const double> diameters_m);

}  // namespace grainlab::grading
