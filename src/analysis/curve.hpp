#pragma once
// The curves of one triaxial test as analysis sees them, whatever file they came from
// (grainlab's history.csv, a lab CSV/TSV, a GDSLAB export). SI units, compression positive,
// strains as fractions measured from the start of shearing (SPEC §1, §7).
#include <cstddef>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "core/expected.hpp"

namespace grainlab::analysis {

inline constexpr double nan = std::numeric_limits<double>::quiet_NaN();

/// Drainage during shear: CIDC (drained) or CIUC (undrained = constant volume).
enum class Loading { Drained, Undrained, Unknown };

std::string_view to_string(Loading l);          ///< "CIDC", "CIUC", "unknown"
Loading loading_from_string(std::string_view s);  ///< CIDC/drained, CIUC/undrained, else Unknown

struct TestCurve {
  std::string name;                    ///< label (file or test name)
  Loading loading = Loading::Unknown;
  std::vector<double> eps_a;           ///< axial strain [-], compression positive
  std::vector<double> eps_v;           ///< volumetric strain [-]; zeros for undrained tests
  std::vector<double> q;               ///< deviator stress q = σ1 − σ3 [Pa]
  std::vector<double> p;               ///< mean effective stress p' [Pa]
  std::vector<double> du;              ///< excess pore pressure Δu [Pa]; empty when unknown
  std::vector<double> e;               ///< void ratio [-]; empty when unknown
  double p0 = nan;                     ///< p'0 [Pa]; NaN: taken as p.front()
  double e0 = nan;                     ///< void ratio at the start of shear; NaN: unknown
  double cu = nan;                     ///< coefficient of uniformity of the grading; NaN: unknown

  std::size_t size() const { return eps_a.size(); }
  /// p'0: the given value, else the first p'.
  double initial_p() const;
  /// ε_d = ε_a − ε_v/3 at point i.
  double eps_d(std::size_t i) const { return eps_a[i] - eps_v[i] / 3.0; }
};

/// Checks sizes (eps_a, eps_v, q, p equal; du, e empty or equal), at least 3 points, every value
/// finite, p' > 0 at the start. The error names the series and index.
Expected<void> validate(const TestCurve& c);

/// Linear interpolation of y at x in a series whose x is not necessarily monotone: the first
/// crossing of x in index order. NaN when x lies outside the series.
double interpolate_first(const std::vector<double>& xs, const std::vector<double>& ys, double x);

}  // namespace grainlab::analysis
