#pragma once
// SPEC §9: comparisons across gradings. y(Cu) = a + b·exp(−c·Cu) by nonlinear least squares
// (Eigen's MINPACK Levenberg–Marquardt, started from a variable-projection scan over c), and
// relative density.
#include <cstddef>
#include <string>
#include <vector>

#include "core/expected.hpp"

namespace grainlab::analysis {

struct ExpFit {
  double a = 0, b = 0, c = 0;
  double r2 = 0;          ///< 1 − SS_res/SS_tot (1 when SS_tot = 0 and the fit is exact)
  double rmse = 0;        ///< √(SS_res/n), in the unit of y
  std::size_t n = 0;      ///< number of points
  int lm_status = 0;      ///< Eigen LevenbergMarquardt status code (1–4: converged)
  double operator()(double cu) const;
};

/// How many gradings the Cu values x stand for: values within `rel_tol` of the smallest of a group
/// count once. The realised Cu of seeds of one grading differ in the third decimal (1.098, 1.101),
/// and counting those as distinct gradings would let a fit through one grading pass as a trend.
std::size_t distinct_cu(const std::vector<double>& x, double rel_tol = 0.02);

/// Fits y(x) = a + b·exp(−c·x). Needs at least 3 points with at least 3 distinct x (by distinct_cu),
/// all finite.
Expected<ExpFit> fit_exponential(const std::vector<double>& x, const std::vector<double>& y);

/// Whether a fit of y(Cu) says anything: "ok", or "not meaningful: …" when it has fewer than 4
/// distinct Cu (by distinct_cu; three parameters pass through three points whatever they are) or c ≤ 0 (no decay
/// towards a plateau with Cu), or "poor: …" when R² < min_r2.
std::string fit_verdict(const ExpFit& f, const std::vector<double>& x, double min_r2 = 0.8);

/// D_r = (e_max − e)/(e_max − e_min) as a fraction; an error when e_max ≤ e_min.
Expected<double> relative_density(double e, double e_max, double e_min);

}  // namespace grainlab::analysis
