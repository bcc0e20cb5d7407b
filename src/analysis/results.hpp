#pragma once
// SPEC §8: the results of one triaxial test, computed from its curves. Pure functions: a
// TestCurve in, numbers out. Every rule with a threshold names it in AnalysisOptions, and
// docs/analysis.md states each rule.
#include <cstddef>
#include <string>
#include <vector>

#include "analysis/curve.hpp"
#include "core/expected.hpp"

namespace grainlab::analysis {

struct AnalysisOptions {
  double q_s_strain = 0.20;          ///< q_s = q at this ε_a [-] (the study: 20 %)
  /// Smoothing used by the first local peak and the instability onset: local linear regression
  /// over a centred axial-strain window of this full width [-].
  double smoothing_window = 0.005;
  /// First local peak: a maximum of the smoothed q followed by a drop of at least this fraction
  /// of max|q| before q rises above it again.
  double peak_prominence = 0.02;
  /// Phase transformation: "none" when min p' ≥ (1 − tol)·p'0.
  double pt_tolerance = 0.002;
  double liquefaction_ratio = 0.01;  ///< "liquefied" when min p' < ratio·p'0
  /// Characteristic state (drained): "none" when max ε_v ≤ this [-] (never contractive).
  double characteristic_tolerance = 1e-5;
  double cs_window = 0.02;           ///< critical state from the last cs_window of ε_a [-]
  /// The window is a critical state only when it is stationary: q changes over it by at most
  /// this fraction of its mean |q| (least-squares slope × window), and, drained, |dε_v/dε_a| is
  /// at most cs_max_dilatancy. Otherwise φ_cs is not reported ("not_reached": q still falling
  /// or rising, the volume still changing).
  double cs_max_q_change = 0.10;
  double cs_max_dilatancy = 0.05;
  double onset_k = 3.0;              ///< onset: smoothed d²W below −k standard errors
  /// Onset: the negative run must span at least this much ε_a [-]; ≤ 0 means smoothing_window.
  double onset_persistence = 0.0;
};

/// One point of the test.
struct StatePoint {
  std::size_t index = 0;
  double eps_a = nan, eps_v = nan, q = nan, p = nan;  ///< [-], [-], [Pa], [Pa]
};

struct ValueAtStrain {
  bool reached = false;  ///< false: the test ends before the strain (value NaN)
  double eps_a = nan, q = nan, p = nan;
};

struct Peak {
  bool found = false;    ///< first local peak: false when q has no maximum with the prominence
  StatePoint point;
};

enum class PtKind { Found, None, Liquefied, NotReached };
std::string_view to_string(PtKind k);  ///< "found", "none", "liquefied", "not_reached"

/// Phase transformation (SPEC §8): minimum p' along the path.
struct PhaseTransformation {
  PtKind kind = PtKind::None;
  StatePoint point;                    ///< the minimum of p' (meaningful unless kind == None)
  double p_min_ratio = nan;            ///< min p' / p'0
};

enum class CharKind { Found, None, NotReached };
std::string_view to_string(CharKind k);  ///< "found", "none", "not_reached"

/// Characteristic state (drained; SPEC §8): dε_v/dε_a = 0, the end of contraction.
struct CharacteristicState {
  CharKind kind = CharKind::None;
  StatePoint point;
};

/// Critical state from the last part of the test.
struct CriticalState {
  bool valid = false;
  double M = nan;           ///< least-squares slope of q against p' through the origin
  double phi_cs = nan;      ///< asin(3M/(6+M)) [rad]
  double e_cs = nan;        ///< mean void ratio over the window; NaN when e and e0 are unknown
  double eps_from = nan, eps_to = nan;
  std::size_t n = 0;        ///< points in the window
  double dq_deps = nan;     ///< slope of q over the window [Pa per unit strain] (stationarity)
  double deps_v_deps = nan; ///< slope of ε_v over the window (stationarity)
  /// q's change over the window relative to its mean |q| (dq_deps × window / mean |q|).
  double q_change = nan;
  /// valid and within AnalysisOptions::cs_max_q_change (and cs_max_dilatancy when drained):
  /// only then are M, φ_cs and e_cs a critical state (to_json reports them; else "not_reached").
  bool stationary = false;
};

/// Second-order work per increment k (between points k and k+1), SPEC §8.
struct SecondOrderWork {
  std::vector<double> eps_a;     ///< ε_a at the increment's midpoint
  std::vector<double> d2w;       ///< dp'·dε_v + dq·dε_d [Pa]
  std::vector<double> d2w_norm;  ///< d2w / (|dσ|·|dε|), |dσ| = √(dp'²+dq²), |dε| = √(dε_v²+dε_d²); 0 when either is 0
  /// Smoothed per point: d²W/dε_a² from local-regression slopes [Pa], and its standard error.
  std::vector<double> smoothed, smoothed_se;
};

/// Instability onset: first ε_a at which d²W < 0 under the noise-robust rule (docs/analysis.md).
struct InstabilityOnset {
  bool found = false;   ///< false: "never"
  double eps_a = nan;
  std::size_t index = 0;  ///< first point of the confirmed negative run
};

struct TestResults {
  std::string name;
  Loading loading = Loading::Unknown;
  double cu = nan, p0 = nan, e0 = nan;
  std::size_t n_points = 0;
  double eps_a_max = nan;
  ValueAtStrain q_s;
  StatePoint peak;               ///< global maximum of q (raw data)
  Peak first_peak;               ///< first local peak of the smoothed q
  PhaseTransformation pt;
  CharacteristicState characteristic;
  CriticalState critical;
  SecondOrderWork d2w;
  InstabilityOnset onset;
  AnalysisOptions options;       ///< the options used (written into the results)
};

/// Local linear regression of y on x at every point, over the points with |x_j − x_i| ≤ half_width
/// (at least 3, widened by index where fewer). Returns slope, its standard error, fitted value.
struct LocalFit {
  std::vector<double> value, slope, slope_se;
};
LocalFit local_linear_fit(const std::vector<double>& x, const std::vector<double>& y, double half_width);

SecondOrderWork second_order_work(const TestCurve& c, const AnalysisOptions& o = {});
InstabilityOnset instability_onset(const TestCurve& c, const SecondOrderWork& w, const AnalysisOptions& o = {});
Peak first_local_peak(const TestCurve& c, const AnalysisOptions& o = {});
PhaseTransformation phase_transformation(const TestCurve& c, const AnalysisOptions& o = {});
CharacteristicState characteristic_state(const TestCurve& c, const AnalysisOptions& o = {});
CriticalState critical_state(const TestCurve& c, const AnalysisOptions& o = {});
/// φ = asin(3M/(6+M)) [rad] (triaxial compression).
double friction_angle_from_M(double M);

/// Every SPEC §8 result; fails (naming the test) when the curve is invalid.
Expected<TestResults> analyze(const TestCurve& c, const AnalysisOptions& o = {});

}  // namespace grainlab::analysis
