#include "analysis/results.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace grainlab::analysis {

std::string_view to_string(PtKind k) {
  switch (k) {
    case PtKind::Found: return "found";
    case PtKind::None: return "none";
    case PtKind::Liquefied: return "liquefied";
    default: return "not_reached";
  }
}

std::string_view to_string(CharKind k) {
  switch (k) {
    case CharKind::Found: return "found";
    case CharKind::None: return "none";
    default: return "not_reached";
  }
}

double friction_angle_from_M(double M) { return std::asin(3.0 * M / (6.0 + M)); }

namespace {

StatePoint point_at(const TestCurve& c, std::size_t i) {
  return StatePoint{i, c.eps_a[i], c.eps_v[i], c.q[i], c.p[i]};
}

struct Line {
  double slope = 0, intercept = 0, slope_se = std::numeric_limits<double>::infinity();
};

// Least-squares line through points [lo, hi] (inclusive), centred at x̄.
Line fit_line(const std::vector<double>& x, const std::vector<double>& y, std::size_t lo, std::size_t hi,
              double& xbar) {
  const double n = static_cast<double>(hi - lo + 1);
  double sx = 0, sy = 0;
  for (std::size_t j = lo; j <= hi; ++j) sx += x[j], sy += y[j];
  xbar = sx / n;
  const double ybar = sy / n;
  double sxx = 0, sxy = 0;
  for (std::size_t j = lo; j <= hi; ++j) {
    const double dx = x[j] - xbar;
    sxx += dx * dx;
    sxy += dx * (y[j] - ybar);
  }
  Line l;
  l.intercept = ybar;
  if (sxx <= 0) return l;
  l.slope = sxy / sxx;
  if (n > 2) {
    double rss = 0;
    for (std::size_t j = lo; j <= hi; ++j) {
      const double r = y[j] - (ybar + l.slope * (x[j] - xbar));
      rss += r * r;
    }
    l.slope_se = std::sqrt(rss / (n - 2) / sxx);
  }
  return l;
}

}  // namespace

LocalFit local_linear_fit(const std::vector<double>& x, const std::vector<double>& y, double half_width) {
  const std::size_t n = x.size();
  LocalFit f;
  f.value.resize(n);
  f.slope.resize(n);
  f.slope_se.resize(n);
  if (n == 0) return f;
  // O(n): window sums from prefix sums (long double, centred on the means so that the
  // differences of large sums keep their digits), window ends by two pointers when x is sorted.
  long double xm = 0, ym = 0;
  for (std::size_t i = 0; i < n; ++i) xm += x[i], ym += y[i];
  xm /= static_cast<long double>(n);
  ym /= static_cast<long double>(n);
  std::vector<long double> Sx(n + 1, 0), Sy(n + 1, 0), Sxx(n + 1, 0), Sxy(n + 1, 0), Syy(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const long double dx = x[i] - xm, dy = y[i] - ym;
    Sx[i + 1] = Sx[i] + dx;
    Sy[i + 1] = Sy[i] + dy;
    Sxx[i + 1] = Sxx[i] + dx * dx;
    Sxy[i + 1] = Sxy[i] + dx * dy;
    Syy[i + 1] = Syy[i] + dy * dy;
  }
  const bool sorted = std::is_sorted(x.begin(), x.end());
  std::size_t plo = 0, phi = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t lo = i, hi = i;
    if (sorted) {
      while (x[i] - x[plo] > half_width) ++plo;
      if (phi < i) phi = i;
      while (phi + 1 < n && x[phi + 1] - x[i] <= half_width) ++phi;
      lo = plo;
      hi = phi;
    } else {
      while (lo > 0 && std::abs(x[lo - 1] - x[i]) <= half_width) --lo;
      while (hi + 1 < n && std::abs(x[hi + 1] - x[i]) <= half_width) ++hi;
    }
    while (hi - lo + 1 < 3 && (lo > 0 || hi + 1 < n)) {
      if (lo > 0) --lo;
      if (hi - lo + 1 < 3 && hi + 1 < n) ++hi;
    }
    const long double m = static_cast<long double>(hi - lo + 1);
    const long double sx = Sx[hi + 1] - Sx[lo], sy = Sy[hi + 1] - Sy[lo];
    const long double sxx = (Sxx[hi + 1] - Sxx[lo]) - sx * sx / m;
    const long double sxy = (Sxy[hi + 1] - Sxy[lo]) - sx * sy / m;
    const long double syy = (Syy[hi + 1] - Syy[lo]) - sy * sy / m;
    const long double xbar = sx / m + xm, ybar = sy / m + ym;
    long double slope = 0, se = std::numeric_limits<long double>::infinity();
    if (sxx > 0) {
      slope = sxy / sxx;
      if (m > 2) {
        const long double rss = std::max<long double>(0, syy - slope * sxy);
        se = std::sqrt(rss / (m - 2) / sxx);
      }
    }
    f.value[i] = static_cast<double>(ybar + slope * (x[i] - xbar));
    f.slope[i] = static_cast<double>(slope);
    f.slope_se[i] = static_cast<double>(se);
  }
  return f;
}

SecondOrderWork second_order_work(const TestCurve& c, const AnalysisOptions& o) {
  SecondOrderWork w;
  const std::size_t n = c.size();
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double dp = c.p[k + 1] - c.p[k], dq = c.q[k + 1] - c.q[k];
    const double dv = c.eps_v[k + 1] - c.eps_v[k], dd = c.eps_d(k + 1) - c.eps_d(k);
    const double d2 = dp * dv + dq * dd;
    const double mag = std::hypot(dp, dq) * std::hypot(dv, dd);
    w.eps_a.push_back(0.5 * (c.eps_a[k] + c.eps_a[k + 1]));
    w.d2w.push_back(d2);
    w.d2w_norm.push_back(mag > 0 ? d2 / mag : 0.0);
  }
  const double h = 0.5 * o.smoothing_window;
  const LocalFit fq = local_linear_fit(c.eps_a, c.q, h);
  const LocalFit fp = local_linear_fit(c.eps_a, c.p, h);
  const LocalFit fv = local_linear_fit(c.eps_a, c.eps_v, h);
  w.smoothed.resize(n);
  w.smoothed_se.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double P = fp.slope[i], Q = fq.slope[i], V = fv.slope[i];
    const double sP = fp.slope_se[i], sQ = fq.slope_se[i], sV = fv.slope_se[i];
    w.smoothed[i] = P * V + Q * (1.0 - V / 3.0);
    // An exactly linear ε_v (e.g. constant volume) has se = 0; inf·0 must not poison the sum.
    auto term = [](double a, double s) { return a == 0 ? 0.0 : (a * s) * (a * s); };
    w.smoothed_se[i] = std::sqrt(term(V, sP) + term(P - Q / 3.0, sV) + term(1.0 - V / 3.0, sQ));
  }
  return w;
}

InstabilityOnset instability_onset(const TestCurve& c, const SecondOrderWork& w, const AnalysisOptions& o) {
  InstabilityOnset r;
  const std::size_t n = w.smoothed.size();
  const double L = o.onset_persistence > 0 ? o.onset_persistence : o.smoothing_window;
  std::size_t i = 0;
  while (i < n) {
    if (!(w.smoothed[i] < 0)) {
      ++i;
      continue;
    }
    std::size_t s = i, t = i;
    bool significant = false;
    while (t < n && w.smoothed[t] < 0) {
      if (w.smoothed[t] < -o.onset_k * w.smoothed_se[t]) significant = true;
      ++t;
    }
    --t;
    if (significant && c.eps_a[t] - c.eps_a[s] >= L) {
      r.found = true;
      r.index = s;
      if (s == 0) {
        r.eps_a = c.eps_a[0];
      } else {
        const double a = w.smoothed[s - 1], b = w.smoothed[s];
        r.eps_a = c.eps_a[s - 1] + (c.eps_a[s] - c.eps_a[s - 1]) * a / (a - b);
      }
      return r;
    }
    i = t + 1;
  }
  return r;
}

Peak first_local_peak(const TestCurve& c, const AnalysisOptions& o) {
  Peak r;
  const std::size_t n = c.size();
  const LocalFit f = local_linear_fit(c.eps_a, c.q, 0.5 * o.smoothing_window);
  const std::vector<double>& v = f.value;
  double qmax = 0;
  for (double x : c.q) qmax = std::max(qmax, std::abs(x));
  const double delta = o.peak_prominence * qmax;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (!(v[i] >= v[i - 1] && v[i] > v[i + 1])) continue;
    double lowest = v[i];
    for (std::size_t k = i + 1; k < n && v[k] <= v[i]; ++k) lowest = std::min(lowest, v[k]);
    if (v[i] - lowest >= delta && delta > 0) {
      // The moving value of an asymmetric peak is shifted; the zero of the local slope is not
      // (to second order). Take the +→− slope change nearest to the candidate, within a window.
      std::size_t best = i;
      double best_dist = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j + 1 < n; ++j) {
        if (std::abs(c.eps_a[j] - c.eps_a[i]) > o.smoothing_window) continue;
        if (f.slope[j] >= 0 && f.slope[j + 1] < 0) {
          const std::size_t k = std::abs(f.slope[j]) <= std::abs(f.slope[j + 1]) ? j : j + 1;
          const double d = std::abs(c.eps_a[k] - c.eps_a[i]);
          if (d < best_dist) best = k, best_dist = d;
        }
      }
      r.found = true;
      r.point = point_at(c, best);
      r.point.q = v[best];
      return r;
    }
  }
  return r;
}

PhaseTransformation phase_transformation(const TestCurve& c, const AnalysisOptions& o) {
  PhaseTransformation r;
  const std::size_t n = c.size();
  const double p0 = c.initial_p();
  const LocalFit f = local_linear_fit(c.eps_a, c.p, 0.5 * o.smoothing_window);
  std::size_t im = 0;
  for (std::size_t i = 1; i < n; ++i)
    if (f.value[i] < f.value[im]) im = i;
  double pmin = c.p[0];
  for (double x : c.p) pmin = std::min(pmin, x);
  r.point = point_at(c, im);
  r.p_min_ratio = pmin / p0;
  if (r.p_min_ratio < o.liquefaction_ratio) {
    r.kind = PtKind::Liquefied;
    for (std::size_t i = 0; i < n; ++i)
      if (c.p[i] == pmin) {
        r.point = point_at(c, i);
        break;
      }
  } else if (f.value[im] >= (1.0 - o.pt_tolerance) * p0 || pmin >= (1.0 - o.pt_tolerance) * p0) {
    // The raw readings decide too: at the first reading the local fit of a p' that rises ever
    // faster (a dilative start) extrapolates below p'0 although no reading is below it
    // (Table 2 test 3 at paper size: smoothed 364 kPa at ε_a = 0, raw min p'0).
    r.kind = PtKind::None;
  } else if (im + 1 == n) {
    r.kind = PtKind::NotReached;
  } else {
    r.kind = PtKind::Found;
  }
  if (r.kind != PtKind::Liquefied) {
    // Report the smoothed state (raw values carry the noise of one reading).
    const LocalFit fq = local_linear_fit(c.eps_a, c.q, 0.5 * o.smoothing_window);
    r.point.p = f.value[im];
    r.point.q = fq.value[im];
  }
  return r;
}

CharacteristicState characteristic_state(const TestCurve& c, const AnalysisOptions& o) {
  CharacteristicState r;
  const std::size_t n = c.size();
  const LocalFit f = local_linear_fit(c.eps_a, c.eps_v, 0.5 * o.smoothing_window);
  std::size_t im = 0;
  for (std::size_t i = 1; i < n; ++i)
    if (f.value[i] > f.value[im]) im = i;
  r.point = point_at(c, im);
  if (f.value[im] <= o.characteristic_tolerance || im == 0) r.kind = CharKind::None;
  else if (im + 1 == n) r.kind = CharKind::NotReached;
  else r.kind = CharKind::Found;
  return r;
}

CriticalState critical_state(const TestCurve& c, const AnalysisOptions& o) {
  CriticalState r;
  const std::size_t n = c.size();
  double emax = c.eps_a[0];
  for (double x : c.eps_a) emax = std::max(emax, x);
  r.eps_to = emax;
  r.eps_from = emax - o.cs_window;
  std::vector<double> x, q, v;
  double sqp = 0, spp = 0, se = 0, sq_abs = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (c.eps_a[i] < r.eps_from) continue;
    x.push_back(c.eps_a[i]);
    q.push_back(c.q[i]);
    v.push_back(c.eps_v[i]);
    sqp += c.q[i] * c.p[i];
    spp += c.p[i] * c.p[i];
    sq_abs += std::abs(c.q[i]);
    if (!c.e.empty()) se += c.e[i];
    else if (std::isfinite(c.e0)) se += c.e0 - (1.0 + c.e0) * c.eps_v[i];
  }
  r.n = x.size();
  if (r.n < 2 || !(spp > 0)) return r;
  r.valid = true;
  r.M = sqp / spp;
  r.phi_cs = friction_angle_from_M(r.M);
  if (!c.e.empty() || std::isfinite(c.e0)) r.e_cs = se / static_cast<double>(r.n);
  double xbar = 0;
  r.dq_deps = fit_line(x, q, 0, r.n - 1, xbar).slope;
  r.deps_v_deps = fit_line(x, v, 0, r.n - 1, xbar).slope;
  const double q_mean = sq_abs / static_cast<double>(r.n);
  r.q_change = q_mean > 0 ? std::abs(r.dq_deps) * (x.back() - x.front()) / q_mean : nan;
  // Stationary: q (and, drained, the volume) no longer changing over the window.
  r.stationary = std::isfinite(r.q_change) && r.q_change <= o.cs_max_q_change &&
                 (c.loading != Loading::Drained || std::abs(r.deps_v_deps) <= o.cs_max_dilatancy);
  return r;
}

Expected<TestResults> analyze(const TestCurve& c, const AnalysisOptions& o) {
  if (auto v = validate(c); !v) return v.error();
  if (!(o.smoothing_window > 0) || !(o.cs_window > 0) || !(o.onset_k >= 0) || !(o.peak_prominence >= 0))
    return make_error("analysis options: windows must be positive and thresholds non-negative");
  TestResults r;
  r.name = c.name;
  r.loading = c.loading;
  r.cu = c.cu;
  r.p0 = c.initial_p();
  r.e0 = c.e0;
  r.n_points = c.size();
  r.options = o;
  r.eps_a_max = *std::max_element(c.eps_a.begin(), c.eps_a.end());
  if (r.eps_a_max >= o.q_s_strain) {
    r.q_s.reached = true;
    r.q_s.eps_a = o.q_s_strain;
    r.q_s.q = interpolate_first(c.eps_a, c.q, o.q_s_strain);
    r.q_s.p = interpolate_first(c.eps_a, c.p, o.q_s_strain);
  }
  std::size_t ip = 0;
  for (std::size_t i = 1; i < c.size(); ++i)
    if (c.q[i] > c.q[ip]) ip = i;
  r.peak = point_at(c, ip);
  r.first_peak = first_local_peak(c, o);
  r.pt = phase_transformation(c, o);
  r.characteristic = characteristic_state(c, o);
  r.critical = critical_state(c, o);
  r.d2w = second_order_work(c, o);
  r.onset = instability_onset(c, r.d2w, o);
  return r;
}

}  // namespace grainlab::analysis
