#pragma once
// SPEC §8 critical state, across tests: the critical state line (CSL) of one grading,
// e_cs(p′) = e_Γ − λ·(p′/p_a)^ξ (Li & Wang 1998), fitted to one critical-state point per test,
// and the state parameter ψ = e − e_cs(p′) (Been & Jefferies 1985) it gives a specimen.
//
// Why this form: the e–log p′ critical state line of sands, and of DEM sphere packings, is curved
// over the stresses tests cover (flat at low p′, steeper at high p′), so the semi-logarithmic
// e_Γ − λ·ln p′ is straight only over a limited range. The power form bends the same way, is
// linear in (p′/p_a)^ξ, and tends to a semi-log line as ξ → 0 (slope λ·ξ per unit ln p′).
//
// How it is fitted: for a fixed ξ the model is linear in (e_Γ, λ), solved by linear least
// squares. With at least 4 distinct p′ levels ξ is free: a grid over [xi_min, xi_max] of the
// residual left after the linear solve (variable projection), then a golden-section search in the
// grid cell pair around the best node. Both are deterministic. With 2 or 3 levels ξ is fixed at
// xi_fixed: three parameters through three points would be an exact fit that tests nothing
// (r² = 1 whatever the data), and two levels cannot determine a curvature at all. docs/analysis.md
// (§4, "Critical state line of a grading") states the rule and the tolerances the tests check.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/curve.hpp"
#include "analysis/results.hpp"
#include "core/expected.hpp"

namespace grainlab::analysis {

inline constexpr const char* csl_schema = "grainlab.csl/1";
/// The fitted form, as written in CslFit::form and the JSON.
inline constexpr const char* csl_form = "e_cs = e_Gamma - lambda*(p'/p_a)^xi";

/// One critical-state point (one test): mean p′ and e over the critical-state window.
struct CslPoint {
  double p = nan;     ///< mean effective stress p′ [Pa], > 0
  double e = nan;     ///< void ratio [-]
  std::string label;  ///< test name
  /// Whether the test's window was a critical state (CriticalState::stationary: q and, drained,
  /// ε_v steady); unknown for a hand-written point. A drained test that still dilates at its end
  /// is denser than critical, so its e lies below the line it should mark.
  std::optional<bool> stationary;
  double q_change = nan;   ///< CriticalState::q_change over the window [-]
  double dilatancy = nan;  ///< dε_v/dε_a over the window [-] (negative: dilating)
};

/// The points of `points` that are not a critical state (stationary == false), as one sentence
/// naming each ("D1: dε_v/dε_a = −0.12, q change 4 %"), or empty when every point is stationary
/// or unknown.
std::string non_stationary_note(const std::vector<CslPoint>& points);

struct CslFitOptions {
  double p_ref = 101325.0;  ///< p_a, the reference pressure of the form [Pa] (1 atm), > 0
  double xi_min = 0.1;      ///< free ξ: lower end of the scan [-], > 0
  double xi_max = 1.5;      ///< free ξ: upper end of the scan [-], > xi_min
  int xi_steps = 280;       ///< free ξ: grid intervals over [xi_min, xi_max] (0.005 by default), ≥ 2
  /// ξ used with 2–3 distinct p′ levels (or always, with fix_xi) [-], > 0. 0.7 is the value
  /// Li & Wang (1998) gave for Toyoura sand, since used for many other sands.
  double xi_fixed = 0.7;
  bool fix_xi = false;      ///< true: use xi_fixed whatever the number of levels
  /// Two p′ count as one level when the larger is below this ratio times the smallest of the level
  /// [-], > 1. Drained tests sheared from one p′0 end at nearly the same p′ (p′0·3/(3 − M)); such a
  /// cluster carries no information on the shape of the line.
  double level_ratio = 1.1;
};

struct CslFit {
  double e_gamma = nan;     ///< e_Γ: e_cs extrapolated to p′ = 0 [-]
  double lambda = nan;      ///< λ > 0 [-]
  double xi = nan;          ///< ξ > 0 [-]
  double p_ref = 101325.0;  ///< p_a [Pa]
  std::string form = csl_form;
  bool xi_fixed = false;    ///< true: ξ was not fitted (too few p′ levels, or fix_xi)
  bool xi_at_bound = false; ///< free ξ ended on xi_min or xi_max: the data ask for a ξ outside the scan
  double r2 = nan;          ///< 1 − SS_res/SS_tot over the points
  double rmse = nan;        ///< √(SS_res/n) [-]
  double max_abs_residual = nan;  ///< max |e − e_cs(p′)| over the points [-]
  std::size_t n = 0;        ///< points used
  std::size_t n_levels = 0; ///< distinct p′ levels among them (CslFitOptions::level_ratio)

  /// e_cs(p′), p′ in Pa; NaN for p′ ≤ 0 or non-finite.
  double operator()(double p) const;
  /// ψ = e − e_cs(p′) (positive: looser than critical, contractive), p′ in Pa.
  double state_parameter(double e, double p) const;
};

/// Fits the CSL. Errors (the message says which point and why): fewer than 2 distinct p′ levels,
/// a non-finite value, p′ ≤ 0, invalid options, or a fitted λ ≤ 0 (e rising with p′ is not a CSL).
Expected<CslFit> fit_critical_state_line(const std::vector<CslPoint>& points, const CslFitOptions& o = {});

/// The critical-state point of one test: analysis::critical_state()'s window (the last cs_window
/// of ε_a) gives e_cs; p′ is the mean p′ over the same readings; stationary, q_change and
/// dilatancy say whether that window is a critical state. An error (naming the test) when the
/// window has too few readings or the void ratio is unknown (no e series and no e0).
Expected<CslPoint> critical_state_point(const TestCurve& c, const AnalysisOptions& o = {});

/// The fit and its points as JSON (schema grainlab.csl/1): e_gamma, lambda, xi, p_ref_kPa,
/// xi_fixed, xi_at_bound, r2, rmse, max_abs_residual, n_points, n_levels, and points[] with
/// label, p_kPa, e, e_cs_fit and residual = e − e_cs_fit (the point's own ψ), and where known
/// stationary, q_change and dilatancy; n_not_stationary counts the points known not to be
/// stationary and, when there are any, "warning" says which (non_stationary_note).
nlohmann::json csl_json(const CslFit& fit, const std::vector<CslPoint>& points);

/// Reads a fit back from csl_json()'s object (or a hand-written one: only e_gamma, lambda, xi and
/// p_ref_kPa are required). The error names `source` and the missing or invalid key.
Expected<CslFit> parse_csl_json(const nlohmann::json& j, std::string_view source);

/// Reads the points[] of csl_json()'s object back (p in Pa); the error names the point and key.
Expected<std::vector<CslPoint>> parse_csl_points(const nlohmann::json& j, std::string_view source);

}  // namespace grainlab::analysis
