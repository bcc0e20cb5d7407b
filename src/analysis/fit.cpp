#include "analysis/fit.hpp"

#include <algorithm>

#include <fmt/format.h>
#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <unsupported/Eigen/NonLinearOptimization>

namespace grainlab::analysis {

double ExpFit::operator()(double cu) const { return a + b * std::exp(-c * cu); }

namespace {

struct ExpFunctor {
  using Scalar = double;
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  const std::vector<double>* x;
  const std::vector<double>* y;
  int inputs() const { return 3; }
  int values() const { return static_cast<int>(x->size()); }
  int operator()(const Eigen::VectorXd& p, Eigen::VectorXd& f) const {
    for (int i = 0; i < values(); ++i) f[i] = p[0] + p[1] * std::exp(-p[2] * (*x)[i]) - (*y)[i];
    return 0;
  }
  int df(const Eigen::VectorXd& p, Eigen::MatrixXd& J) const {
    for (int i = 0; i < values(); ++i) {
      const double ex = std::exp(-p[2] * (*x)[i]);
      J(i, 0) = 1.0;
      J(i, 1) = ex;
      J(i, 2) = -p[1] * (*x)[i] * ex;
    }
    return 0;
  }
};

// For a fixed c, the best a, b are linear least squares; returns SS_res.
double project(const std::vector<double>& x, const std::vector<double>& y, double c, double& a, double& b) {
  const Eigen::Index n = static_cast<Eigen::Index>(x.size());
  Eigen::MatrixXd A(n, 2);
  Eigen::VectorXd Y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    A(i, 0) = 1.0;
    A(i, 1) = std::exp(-c * x[static_cast<std::size_t>(i)]);
    Y[i] = y[static_cast<std::size_t>(i)];
  }
  const Eigen::Vector2d s = A.colPivHouseholderQr().solve(Y);
  a = s[0];
  b = s[1];
  return (A * s - Y).squaredNorm();
}

}  // namespace

std::size_t distinct_cu(const std::vector<double>& x, double rel_tol) {
  std::vector<double> d = x;
  std::sort(d.begin(), d.end());
  std::size_t groups = 0;
  double first = 0;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (i == 0 || d[i] > first * (1.0 + rel_tol)) {
      ++groups;
      first = d[i];
    }
  return groups;
}

Expected<ExpFit> fit_exponential(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size()) return make_error("exponential fit: {} x values but {} y values", x.size(), y.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
      return make_error("exponential fit: point {} is not finite", i);
  if (const std::size_t distinct = distinct_cu(x); distinct < 3)
    return make_error("exponential fit y = a + b·exp(−c·Cu) needs at least 3 distinct Cu values (within 2 % count "
                      "as one grading), got {}",
                      distinct);
  const auto [xmin, xmax] = std::minmax_element(x.begin(), x.end());
  const double range = *xmax - *xmin;
  // Variable projection scan over c (log-spaced, both signs are not needed for decaying trends,
  // but a growing trend is allowed through negative c).
  double best = std::numeric_limits<double>::infinity(), c0 = 1.0 / range;
  for (int sign : {1, -1})
    for (int k = 0; k <= 240; ++k) {
      const double c = sign * std::pow(10.0, -3.0 + 4.5 * k / 240.0) / range;
      if (sign < 0 && -c * *xmax > 50) continue;
      double a = 0, b = 0;
      const double ss = project(x, y, c, a, b);
      if (ss < best) best = ss, c0 = c;
    }
  double a0 = 0, b0 = 0;
  project(x, y, c0, a0, b0);
  ExpFunctor f{&x, &y};
  Eigen::VectorXd p(3);
  p << a0, b0, c0;
  Eigen::LevenbergMarquardt<ExpFunctor> lm(f);
  lm.parameters.xtol = 1e-14;
  lm.parameters.ftol = 1e-14;
  lm.parameters.maxfev = 2000;
  const int status = static_cast<int>(lm.minimize(p));
  ExpFit r;
  r.a = p[0];
  r.b = p[1];
  r.c = p[2];
  r.lm_status = status;
  r.n = x.size();
  double ybar = 0;
  for (double v : y) ybar += v;
  ybar /= static_cast<double>(y.size());
  double ss_res = 0, ss_tot = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    ss_res += (r(x[i]) - y[i]) * (r(x[i]) - y[i]);
    ss_tot += (y[i] - ybar) * (y[i] - ybar);
  }
  // Keep the scan's answer when LM wandered off (it never should, but never report worse).
  if (!(ss_res <= best * (1 + 1e-12)) ) {
    r.a = a0, r.b = b0, r.c = c0;
    ss_res = best;
  }
  r.rmse = std::sqrt(ss_res / static_cast<double>(x.size()));
  r.r2 = ss_tot > 0 ? 1.0 - ss_res / ss_tot : 1.0;
  return r;
}

Expected<double> relative_density(double e, double e_max, double e_min) {
  if (!std::isfinite(e) || !std::isfinite(e_max) || !std::isfinite(e_min))
    return make_error("relative density: e, e_max and e_min must be finite");
  if (!(e_max > e_min)) return make_error("relative density: e_max ({}) must exceed e_min ({})", e_max, e_min);
  return (e_max - e) / (e_max - e_min);
}

std::string fit_verdict(const ExpFit& f, const std::vector<double>& x, double min_r2) {
  const std::size_t distinct = distinct_cu(x);
  if (distinct < 4) return fmt::format("not meaningful: {} distinct Cu for 3 parameters", distinct);
  if (!(f.c > 0)) return "not meaningful: c <= 0 (no decay with Cu)";
  if (!(f.r2 >= min_r2)) return fmt::format("poor: R2 = {:.3f} < {:.2f}", f.r2, min_r2);
  return "ok";
}

}  // namespace grainlab::analysis
