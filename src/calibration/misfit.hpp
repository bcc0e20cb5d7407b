#pragma once
// The misfit between DEM and lab curves (docs/calibration.md §misfit).
//
// Both curves are resampled on one strain grid ε_k = ε_start + k·(ε_end − ε_start)/(n − 1),
// k = 0 … n−1, by linear interpolation in ε_a (the first crossing of ε_k in the record order,
// analysis::interpolate_first). A curve must reach ε_end, else it is an error (for lab curves:
// bad input, caught before any DEM run).
//
// Terms (each dimensionless; lab values on the grid are L_k, DEM values D_k):
//   drained_q       RMS_k(D_k − L_k) / range_k(L_k)    with y = q
//   drained_eps_v   RMS_k(D_k − L_k) / range_k(L_k)    with y = ε_v
//   undrained_q     RMS_k(D_k − L_k) / range_k(L_k)    with y = q
//   undrained_path  distance between the stress paths in the (p', q) plane, both coordinates
//                   divided by one scale S = max(range_k p'_L, range_k q_L) (the lab path's
//                   larger extent): sqrt(½·[mean_k d(D_k, L)² + mean_k d(L_k, D)²]),
//                   where d(P, C) is the distance from point P to the polyline C (the other
//                   curve's grid points joined in order). Symmetric, and independent of how the
//                   two paths are paced in strain.
//   RMS_k(x_k) = sqrt(mean_k x_k²); range_k(L_k) = max_k L_k − min_k L_k (must be > 0).
// Total: J = Σ_i w_i·T_i² over the terms with weight w_i > 0 (a weighted sum of squared
// normalised RMS distances, smooth near the minimum, which suits BOBYQA's quadratic models).
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "analysis/curve.hpp"
#include "core/expected.hpp"

namespace grainlab::calibration {

struct StrainGrid {
  double start = 0.0;   ///< ε_start [-]
  double end = 0.05;    ///< ε_end [-]
  int points = 51;      ///< n ≥ 2
  Expected<void> validate() const;
  std::vector<double> values() const;
};

/// A curve on the grid.
struct GridCurve {
  std::vector<double> eps_a, q, eps_v, p;  ///< [-], [Pa], [-], [Pa]
  double p0 = 0;                            ///< the curve's p'0 [Pa]
};

/// Resamples q, ε_v and p' of `c` on the grid. Errors when the curve does not reach the grid's
/// end (naming `what`, its last ε_a and the grid end) or is not valid.
Expected<GridCurve> resample(const analysis::TestCurve& c, const StrainGrid& grid, const std::string& what);

/// sqrt(mean (a_k − b_k)²) over equal-length series.
double rms_difference(const std::vector<double>& a, const std::vector<double>& b);
/// max − min.
double value_range(const std::vector<double>& v);
/// RMS(model − lab) / range(lab); NaN when the range is 0.
double normalised_rms(const std::vector<double>& model, const std::vector<double>& lab);
/// Distance from (px, py) to the polyline through (xs, ys) (a single point when size 1).
double point_polyline_distance(double px, double py, const std::vector<double>& xs, const std::vector<double>& ys);
/// The symmetric path distance of the header, coordinates divided by `scale`.
double path_distance(const std::vector<double>& model_p, const std::vector<double>& model_q,
                     const std::vector<double>& lab_p, const std::vector<double>& lab_q, double scale);

struct MisfitWeights {
  double drained_q = 1.0;
  double drained_eps_v = 1.0;
  double undrained_q = 1.0;
  double undrained_path = 1.0;
  Expected<void> validate() const;
};

/// Term names, in this order: drained_q, drained_eps_v, undrained_q, undrained_path.
const std::vector<std::string>& term_names();

struct MisfitTerms {
  std::map<std::string, double> terms;  ///< the terms that apply (weight > 0 and curves given)
  double total = 0;                     ///< J = Σ w_i·T_i²
};

/// The stress-path scale S of a lab curve: max(range p', range q) on the grid.
double path_scale(const GridCurve& lab);

/// Checks that the lab curves can be used with these weights (a used term needs a lab range
/// > 0, for the path S > 0); `names` say which file each curve came from.
Expected<void> check_lab_curves(const GridCurve* drained, const GridCurve* undrained, const MisfitWeights& w,
                                const std::string& drained_name, const std::string& undrained_name);

/// The misfit. A test whose lab or DEM curve is null contributes nothing.
MisfitTerms misfit(const GridCurve* lab_drained, const GridCurve* dem_drained, const GridCurve* lab_undrained,
                   const GridCurve* dem_undrained, const MisfitWeights& w);

}  // namespace grainlab::calibration
