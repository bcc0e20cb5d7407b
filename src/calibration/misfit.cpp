#include "calibration/misfit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace grainlab::calibration {

Expected<void> StrainGrid::validate() const {
  if (!std::isfinite(start) || !std::isfinite(end) || !(start >= 0))
    return make_error("misfit.eps_start must be >= 0 and finite, got {}", start);
  if (!(end > start)) return make_error("misfit: expected eps_start < eps_end, got eps_start = {}, eps_end = {}", start, end);
  if (points < 2) return make_error("misfit.points must be >= 2, got {}", points);
  return {};
}

std::vector<double> StrainGrid::values() const {
  std::vector<double> v(static_cast<std::size_t>(points));
  for (int k = 0; k < points; ++k) v[static_cast<std::size_t>(k)] = start + (end - start) * k / (points - 1);
  v.back() = end;
  return v;
}

Expected<GridCurve> resample(const analysis::TestCurve& c, const StrainGrid& grid, const std::string& what) {
  if (auto r = analysis::validate(c); !r) return make_error("{}: {}", what, r.error().message);
  const double reach = *std::max_element(c.eps_a.begin(), c.eps_a.end());
  if (reach < grid.end)
    return make_error("{}: the curve reaches eps_a = {:.6g} only, shorter than the strain grid (misfit.eps_end = {:.6g})",
                      what, reach, grid.end);
  const double first = *std::min_element(c.eps_a.begin(), c.eps_a.end());
  if (first > grid.start)
    return make_error("{}: the curve starts at eps_a = {:.6g}, after the strain grid's start (misfit.eps_start = {:.6g})",
                      what, first, grid.start);
  GridCurve g;
  g.eps_a = grid.values();
  g.p0 = c.initial_p();
  for (double e : g.eps_a) {
    g.q.push_back(analysis::interpolate_first(c.eps_a, c.q, e));
    g.eps_v.push_back(analysis::interpolate_first(c.eps_a, c.eps_v, e));
    g.p.push_back(analysis::interpolate_first(c.eps_a, c.p, e));
    if (!std::isfinite(g.q.back()) || !std::isfinite(g.p.back()) || !std::isfinite(g.eps_v.back()))
      return make_error("{}: cannot interpolate at eps_a = {:.6g}", what, e);
  }
  return g;
}

double rms_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t k = 0; k < a.size(); ++k) s += (a[k] - b[k]) * (a[k] - b[k]);
  return a.empty() ? 0.0 : std::sqrt(s / static_cast<double>(a.size()));
}

double value_range(const std::vector<double>& v) {
  if (v.empty()) return 0;
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return *hi - *lo;
}

double normalised_rms(const std::vector<double>& model, const std::vector<double>& lab) {
  const double r = value_range(lab);
  if (!(r > 0)) return std::numeric_limits<double>::quiet_NaN();
  return rms_difference(model, lab) / r;
}

double point_polyline_distance(double px, double py, const std::vector<double>& xs, const std::vector<double>& ys) {
  if (xs.empty()) return std::numeric_limits<double>::quiet_NaN();
  double best = std::hypot(px - xs[0], py - ys[0]);
  for (std::size_t k = 0; k + 1 < xs.size(); ++k) {
    const double ax = xs[k], ay = ys[k], dx = xs[k + 1] - ax, dy = ys[k + 1] - ay;
    const double l2 = dx * dx + dy * dy;
    double t = l2 > 0 ? ((px - ax) * dx + (py - ay) * dy) / l2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    best = std::min(best, std::hypot(px - (ax + t * dx), py - (ay + t * dy)));
  }
  return best;
}

double path_distance(const std::vector<double>& model_p, const std::vector<double>& model_q,
                     const std::vector<double>& lab_p, const std::vector<double>& lab_q, double scale) {
  auto scaled = [scale](const std::vector<double>& v) {
    std::vector<double> s(v);
    for (double& x : s) x /= scale;
    return s;
  };
  const auto mp = scaled(model_p), mq = scaled(model_q), lp = scaled(lab_p), lq = scaled(lab_q);
  double s1 = 0, s2 = 0;
  for (std::size_t k = 0; k < mp.size(); ++k) {
    const double d = point_polyline_distance(mp[k], mq[k], lp, lq);
    s1 += d * d;
  }
  for (std::size_t k = 0; k < lp.size(); ++k) {
    const double d = point_polyline_distance(lp[k], lq[k], mp, mq);
    s2 += d * d;
  }
  return std::sqrt(0.5 * (s1 / static_cast<double>(mp.size()) + s2 / static_cast<double>(lp.size())));
}

double path_scale(const GridCurve& lab) { return std::max(value_range(lab.p), value_range(lab.q)); }

Expected<void> MisfitWeights::validate() const {
  const std::pair<const char*, double> w[] = {{"drained_q", drained_q}, {"drained_eps_v", drained_eps_v},
                                              {"undrained_q", undrained_q}, {"undrained_path", undrained_path}};
  double sum = 0;
  for (const auto& [name, v] : w) {
    if (!(v >= 0) || !std::isfinite(v)) return make_error("misfit.weights.{}: expected a number >= 0, got {}", name, v);
    sum += v;
  }
  if (!(sum > 0)) return make_error("misfit.weights: every weight is 0, nothing to fit");
  return {};
}

const std::vector<std::string>& term_names() {
  static const std::vector<std::string> n = {"drained_q", "drained_eps_v", "undrained_q", "undrained_path"};
  return n;
}

Expected<void> check_lab_curves(const GridCurve* d, const GridCurve* u, const MisfitWeights& w,
                                const std::string& dn, const std::string& un) {
  if (d && w.drained_q > 0 && !(value_range(d->q) > 0))
    return make_error("{}: q is constant on the strain grid, so drained_q cannot be normalised (set misfit.weights.drained_q = 0)", dn);
  if (d && w.drained_eps_v > 0 && !(value_range(d->eps_v) > 0))
    return make_error("{}: eps_v is constant on the strain grid, so drained_eps_v cannot be normalised (set misfit.weights.drained_eps_v = 0)", dn);
  if (u && w.undrained_q > 0 && !(value_range(u->q) > 0))
    return make_error("{}: q is constant on the strain grid, so undrained_q cannot be normalised (set misfit.weights.undrained_q = 0)", un);
  if (u && w.undrained_path > 0 && !(path_scale(*u) > 0))
    return make_error("{}: the stress path is a single point on the strain grid, so undrained_path cannot be normalised (set misfit.weights.undrained_path = 0)", un);
  return {};
}

MisfitTerms misfit(const GridCurve* ld, const GridCurve* dd, const GridCurve* lu, const GridCurve* du,
                   const MisfitWeights& w) {
  MisfitTerms m;
  auto add = [&](const char* name, double weight, double value) {
    if (!(weight > 0)) return;
    m.terms[name] = value;
    m.total += weight * value * value;
  };
  if (ld && dd) {
    add("drained_q", w.drained_q, normalised_rms(dd->q, ld->q));
    add("drained_eps_v", w.drained_eps_v, normalised_rms(dd->eps_v, ld->eps_v));
  }
  if (lu && du) {
    add("undrained_q", w.undrained_q, normalised_rms(du->q, lu->q));
    add("undrained_path", w.undrained_path, path_distance(du->p, du->q, lu->p, lu->q, path_scale(*lu)));
  }
  return m;
}

}  // namespace grainlab::calibration
