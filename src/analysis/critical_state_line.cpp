#include "analysis/critical_state_line.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <Eigen/Dense>
#include <fmt/format.h>

namespace grainlab::analysis {

double CslFit::operator()(double p) const {
  if (!std::isfinite(p) || !(p > 0)) return nan;
  return e_gamma - lambda * std::pow(p / p_ref, xi);
}

double CslFit::state_parameter(double e, double p) const { return e - (*this)(p); }

namespace {

using nlohmann::json;

struct LinearSolution {
  double e_gamma = nan, lambda = nan;
  double ss = std::numeric_limits<double>::infinity();  ///< SS_res
};

// For a fixed ξ, e = e_Γ − λ·x with x = (p′/p_a)^ξ is linear in (e_Γ, λ): least squares.
LinearSolution solve_linear(const std::vector<CslPoint>& pts, double p_ref, double xi) {
  const auto n = static_cast<Eigen::Index>(pts.size());
  Eigen::MatrixXd A(n, 2);
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& q = pts[static_cast<std::size_t>(i)];
    A(i, 0) = 1.0;
    A(i, 1) = -std::pow(q.p / p_ref, xi);
    y[i] = q.e;
  }
  const Eigen::Vector2d s = A.colPivHouseholderQr().solve(y);
  LinearSolution r;
  r.e_gamma = s[0];
  r.lambda = s[1];
  r.ss = (A * s - y).squaredNorm();
  if (!std::isfinite(r.ss)) r.ss = std::numeric_limits<double>::infinity();
  return r;
}

// Levels of p′: sorted, a new level starts when p′ ≥ ratio × the smallest p′ of the current one.
std::size_t count_levels(std::vector<double> p, double ratio) {
  if (p.empty()) return 0;
  std::sort(p.begin(), p.end());
  std::size_t levels = 1;
  double start = p.front();
  for (double v : p)
    if (v >= ratio * start) {
      ++levels;
      start = v;
    }
  return levels;
}

// Minimum of SS(ξ) on [lo, hi] by golden-section search, taking SS as unimodal on the two grid
// cells around the best grid node (the caller keeps the grid node if the search does worse). At
// most 80 steps: the bracket shrinks by 0.618 per step, so a 0.01 bracket ends below 1e-18.
double golden_section(const std::vector<CslPoint>& pts, double p_ref, double lo, double hi) {
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = lo, b = hi;
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = solve_linear(pts, p_ref, c).ss, fd = solve_linear(pts, p_ref, d).ss;
  for (int k = 0; k < 80 && b - a > 1e-15 * std::max(1.0, std::abs(b)); ++k) {
    if (fc <= fd) {
      b = d, d = c, fd = fc;
      c = b - g * (b - a);
      fc = solve_linear(pts, p_ref, c).ss;
    } else {
      a = c, c = d, fc = fd;
      d = a + g * (b - a);
      fd = solve_linear(pts, p_ref, d).ss;
    }
  }
  return fc <= fd ? c : d;
}

Expected<void> validate_options(const CslFitOptions& o) {
  if (!(std::isfinite(o.p_ref) && o.p_ref > 0))
    return make_error("critical state line: p_ref = {} Pa must be positive", o.p_ref);
  if (!(std::isfinite(o.xi_fixed) && o.xi_fixed > 0))
    return make_error("critical state line: xi_fixed = {} must be positive", o.xi_fixed);
  if (!(std::isfinite(o.xi_min) && std::isfinite(o.xi_max) && o.xi_min > 0 && o.xi_max > o.xi_min))
    return make_error("critical state line: the ξ scan [{}, {}] must satisfy 0 < xi_min < xi_max", o.xi_min,
                      o.xi_max);
  if (o.xi_steps < 2) return make_error("critical state line: xi_steps = {} must be at least 2", o.xi_steps);
  if (!(std::isfinite(o.level_ratio) && o.level_ratio > 1))
    return make_error("critical state line: level_ratio = {} must exceed 1", o.level_ratio);
  return {};
}

std::string point_name(const CslPoint& q, std::size_t i) {
  return q.label.empty() ? fmt::format("point {}", i) : fmt::format("point {} ('{}')", i, q.label);
}

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

Expected<CslFit> fit_critical_state_line(const std::vector<CslPoint>& pts, const CslFitOptions& o) {
  if (auto v = validate_options(o); !v) return v.error();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!std::isfinite(pts[i].p) || !std::isfinite(pts[i].e))
      return make_error("critical state line: {} is not finite (p′ = {} Pa, e = {})", point_name(pts[i], i), pts[i].p,
                        pts[i].e);
    if (!(pts[i].p > 0))
      return make_error("critical state line: {} has p′ = {} Pa; p′ must be positive", point_name(pts[i], i),
                        pts[i].p);
  }
  std::vector<double> ps;
  for (const auto& q : pts) ps.push_back(q.p);
  const std::size_t levels = count_levels(ps, o.level_ratio);
  if (levels < 2) {
    if (pts.empty()) return make_error("critical state line: no critical-state points");
    const auto [lo, hi] = std::minmax_element(ps.begin(), ps.end());
    return make_error(
        "critical state line: {} point(s), all at about one p′ ({:.4g}–{:.4g} kPa, within a ratio of {}); "
        "a line needs tests ending at at least 2 distinct mean stresses",
        pts.size(), *lo / 1e3, *hi / 1e3, o.level_ratio);
  }

  CslFit f;
  f.p_ref = o.p_ref;
  f.n = pts.size();
  f.n_levels = levels;
  f.xi_fixed = o.fix_xi || levels < 4;
  LinearSolution best;
  if (f.xi_fixed) {
    f.xi = o.xi_fixed;
    best = solve_linear(pts, o.p_ref, f.xi);
  } else {
    // Grid, then golden section over the two cells around the best node.
    const double h = (o.xi_max - o.xi_min) / o.xi_steps;
    int kbest = 0;
    for (int k = 0; k <= o.xi_steps; ++k) {
      const auto s = solve_linear(pts, o.p_ref, o.xi_min + h * k);
      if (s.ss < best.ss) best = s, kbest = k;
    }
    const double lo = o.xi_min + h * std::max(0, kbest - 1);
    const double hi = o.xi_min + h * std::min(o.xi_steps, kbest + 1);
    const double xi = golden_section(pts, o.p_ref, lo, hi);
    const auto refined = solve_linear(pts, o.p_ref, xi);
    f.xi = o.xi_min + h * kbest;
    if (refined.ss <= best.ss) best = refined, f.xi = xi;  // never report worse than the grid
    const double edge = 1e-6 * (o.xi_max - o.xi_min);
    f.xi_at_bound = f.xi - o.xi_min < edge || o.xi_max - f.xi < edge;
  }
  f.e_gamma = best.e_gamma;
  f.lambda = best.lambda;
  if (!(best.lambda > 0))
    return make_error(
        "critical state line: the fitted λ = {:.4g} is not positive (ξ = {:.3g}): e does not fall as p′ rises "
        "over these {} points, which is not a critical state line (check the tests reached critical state)",
        best.lambda, f.xi, pts.size());

  double ebar = 0;
  for (const auto& q : pts) ebar += q.e;
  ebar /= static_cast<double>(pts.size());
  double ss_res = 0, ss_tot = 0, max_abs = 0;
  for (const auto& q : pts) {
    const double r = q.e - f(q.p);
    ss_res += r * r;
    ss_tot += (q.e - ebar) * (q.e - ebar);
    max_abs = std::max(max_abs, std::abs(r));
  }
  f.r2 = ss_tot > 0 ? 1.0 - ss_res / ss_tot : 1.0;
  f.rmse = std::sqrt(ss_res / static_cast<double>(pts.size()));
  f.max_abs_residual = max_abs;
  return f;
}

Expected<CslPoint> critical_state_point(const TestCurve& c, const AnalysisOptions& o) {
  if (auto v = validate(c); !v) return make_error("{}: {}", c.name, v.error().message);
  const CriticalState cs = critical_state(c, o);
  if (!cs.valid)
    return make_error("{}: no critical state (fewer than 2 readings in the last {} of axial strain)", c.name,
                      o.cs_window);
  if (!std::isfinite(cs.e_cs))
    return make_error("{}: critical-state void ratio unknown (no void ratio series and no e0)", c.name);
  double sp = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.eps_a[i] >= cs.eps_from) sp += c.p[i], ++n;  // the readings critical_state() averaged
  CslPoint pt{sp / static_cast<double>(n), cs.e_cs, c.name};
  pt.stationary = cs.stationary;
  pt.q_change = cs.q_change;
  pt.dilatancy = c.loading == Loading::Drained ? cs.deps_v_deps : nan;
  return pt;
}

std::string non_stationary_note(const std::vector<CslPoint>& points) {
  std::string list;
  std::size_t n = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const CslPoint& q = points[i];
    if (!q.stationary.has_value() || *q.stationary) continue;
    ++n;
    std::string what = fmt::format("q change {:.0f} %", 100 * q.q_change);
    if (std::isfinite(q.dilatancy)) what = fmt::format("dε_v/dε_a = {:+.3f}, ", q.dilatancy) + what;
    list += fmt::format("{}{}: {}", list.empty() ? "" : "; ", q.label.empty() ? fmt::format("point {}", i) : q.label,
                        what);
  }
  if (n == 0) return {};
  return fmt::format(
      "{} of {} tests had not reached a critical state at their end ({}); a test still dilating is denser than "
      "critical, so the line lies too low and every ψ from it too high: run the tests further ([csl] final_strain)",
      n, points.size(), list);
}

json csl_json(const CslFit& f, const std::vector<CslPoint>& points) {
  json pts = json::array();
  std::size_t not_stationary = 0;
  for (const auto& q : points) {
    const double fit = f(q.p);
    json pt = {{"label", q.label},
               {"p_kPa", num(q.p / 1e3)},
               {"e", num(q.e)},
               {"e_cs_fit", num(fit)},
               {"residual", num(q.e - fit)}};
    if (q.stationary) {
      pt["stationary"] = *q.stationary;
      pt["q_change"] = num(q.q_change);
      pt["dilatancy"] = num(q.dilatancy);
      if (!*q.stationary) ++not_stationary;
    }
    pts.push_back(std::move(pt));
  }
  json out = {{"schema", csl_schema},
          {"form", f.form},
          {"e_gamma", num(f.e_gamma)},
          {"lambda", num(f.lambda)},
          {"xi", num(f.xi)},
          {"p_ref_kPa", num(f.p_ref / 1e3)},
          {"xi_fixed", f.xi_fixed},
          {"xi_at_bound", f.xi_at_bound},
          {"r2", num(f.r2)},
          {"rmse", num(f.rmse)},
          {"max_abs_residual", num(f.max_abs_residual)},
          {"n_points", f.n},
          {"n_levels", f.n_levels},
          {"n_not_stationary", not_stationary},
          {"points", pts}};
  if (const std::string w = non_stationary_note(points); !w.empty()) out["warning"] = w;
  return out;
}

namespace {

// A required number: the error names the key.
Expected<double> required_number(const json& j, const char* key, std::string_view source) {
  if (!j.contains(key)) return make_error("{}: critical state line: missing key '{}'", source, key);
  const json& v = j.at(key);
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    return make_error("{}: critical state line: key '{}' must be a finite number, got {}", source, key, v.dump());
  return v.get<double>();
}

// An optional number: NaN when absent or null.
Expected<double> optional_number(const json& j, const char* key, std::string_view source) {
  if (!j.contains(key) || j.at(key).is_null()) return nan;
  if (!j.at(key).is_number())
    return make_error("{}: critical state line: key '{}' must be a number or null, got {}", source, key,
                      j.at(key).dump());
  return j.at(key).get<double>();
}

Expected<bool> optional_bool(const json& j, const char* key, std::string_view source) {
  if (!j.contains(key)) return false;
  if (!j.at(key).is_boolean())
    return make_error("{}: critical state line: key '{}' must be true or false, got {}", source, key, j.at(key).dump());
  return j.at(key).get<bool>();
}

}  // namespace

Expected<CslFit> parse_csl_json(const json& j, std::string_view source) {
  if (!j.is_object()) return make_error("{}: critical state line: expected a JSON object", source);
  if (j.contains("schema") && j.at("schema") != csl_schema)
    return make_error("{}: critical state line: schema {} is not {}", source, j.at("schema").dump(), csl_schema);
  if (j.contains("form") && j.at("form") != csl_form)
    return make_error("{}: critical state line: form {} is not the supported \"{}\"", source, j.at("form").dump(),
                      csl_form);
  CslFit f;
  auto e_gamma = required_number(j, "e_gamma", source);
  if (!e_gamma) return e_gamma.error();
  auto lambda = required_number(j, "lambda", source);
  if (!lambda) return lambda.error();
  auto xi = required_number(j, "xi", source);
  if (!xi) return xi.error();
  auto p_ref = required_number(j, "p_ref_kPa", source);
  if (!p_ref) return p_ref.error();
  if (!(*lambda > 0)) return make_error("{}: critical state line: lambda = {} must be positive", source, *lambda);
  if (!(*xi > 0)) return make_error("{}: critical state line: xi = {} must be positive", source, *xi);
  if (!(*p_ref > 0)) return make_error("{}: critical state line: p_ref_kPa = {} must be positive", source, *p_ref);
  f.e_gamma = *e_gamma;
  f.lambda = *lambda;
  f.xi = *xi;
  f.p_ref = *p_ref * 1e3;
  using Num = std::pair<const char*, double*>;
  for (const auto& [key, out] : {Num{"r2", &f.r2}, Num{"rmse", &f.rmse}, Num{"max_abs_residual", &f.max_abs_residual}}) {
    auto v = optional_number(j, key, source);
    if (!v) return v.error();
    *out = *v;
  }
  using Flag = std::pair<const char*, bool*>;
  for (const auto& [key, out] : {Flag{"xi_fixed", &f.xi_fixed}, Flag{"xi_at_bound", &f.xi_at_bound}}) {
    auto v = optional_bool(j, key, source);
    if (!v) return v.error();
    *out = *v;
  }
  using Count = std::pair<const char*, std::size_t*>;
  for (const auto& [key, out] : {Count{"n_points", &f.n}, Count{"n_levels", &f.n_levels}}) {
    if (!j.contains(key)) continue;
    if (!j.at(key).is_number_unsigned())
      return make_error("{}: critical state line: key '{}' must be a non-negative integer, got {}", source, key,
                        j.at(key).dump());
    *out = j.at(key).get<std::size_t>();
  }
  return f;
}

Expected<std::vector<CslPoint>> parse_csl_points(const json& j, std::string_view source) {
  if (!j.is_object() || !j.contains("points"))
    return make_error("{}: critical state line: missing key 'points'", source);
  const json& a = j.at("points");
  if (!a.is_array()) return make_error("{}: critical state line: 'points' must be an array", source);
  std::vector<CslPoint> out;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::string where = fmt::format("{} points[{}]", source, i);
    if (!a[i].is_object()) return make_error("{}: critical state line: expected an object", where);
    auto p = required_number(a[i], "p_kPa", where);
    if (!p) return p.error();
    auto e = required_number(a[i], "e", where);
    if (!e) return e.error();
    CslPoint q{*p * 1e3, *e, {}};
    if (a[i].contains("label")) {
      if (!a[i].at("label").is_string())
        return make_error("{}: critical state line: key 'label' must be a string", where);
      q.label = a[i].at("label").get<std::string>();
    }
    if (a[i].contains("stationary")) {
      auto st = optional_bool(a[i], "stationary", where);
      if (!st) return st.error();
      q.stationary = *st;
      for (const auto& [key, out] : {std::pair<const char*, double*>{"q_change", &q.q_change},
                                     std::pair<const char*, double*>{"dilatancy", &q.dilatancy}}) {
        auto v = optional_number(a[i], key, where);
        if (!v) return v.error();
        *out = *v;
      }
    }
    out.push_back(std::move(q));
  }
  return out;
}

}  // namespace grainlab::analysis
