#include "analysis/curve.hpp"

#include <cmath>

namespace grainlab::analysis {

std::string_view to_string(Loading l) {
  switch (l) {
    case Loading::Drained: return "CIDC";
    case Loading::Undrained: return "CIUC";
    default: return "unknown";
  }
}

Loading loading_from_string(std::string_view s) {
  if (s == "CIDC" || s == "cidc" || s == "drained") return Loading::Drained;
  if (s == "CIUC" || s == "ciuc" || s == "undrained") return Loading::Undrained;
  return Loading::Unknown;
}

double TestCurve::initial_p() const {
  if (std::isfinite(p0)) return p0;
  return p.empty() ? nan : p.front();
}

namespace {
Expected<void> check_series(const std::vector<double>& v, const char* name, std::size_t n, bool optional) {
  if (optional && v.empty()) return {};
  if (v.size() != n) return make_error("series {} has {} values, eps_a has {}", name, v.size(), n);
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) return make_error("series {} is not finite at point {}", name, i);
  return {};
}
}  // namespace

Expected<void> validate(const TestCurve& c) {
  const std::size_t n = c.eps_a.size();
  if (n < 3) return make_error("test '{}' has {} points; at least 3 are needed", c.name, n);
  for (auto r : {check_series(c.eps_a, "eps_a", n, false), check_series(c.eps_v, "eps_v", n, false),
                 check_series(c.q, "q", n, false), check_series(c.p, "p'", n, false),
                 check_series(c.du, "du", n, true), check_series(c.e, "e", n, true)})
    if (!r) return make_error("test '{}': {}", c.name, r.error().message);
  if (!(c.initial_p() > 0)) return make_error("test '{}': p'0 must be positive", c.name);
  return {};
}

double interpolate_first(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
    const double a = xs[i], b = xs[i + 1];
    if ((a <= x && x <= b) || (b <= x && x <= a)) {
      if (a == b) return ys[i];
      const double t = (x - a) / (b - a);
      return ys[i] + t * (ys[i + 1] - ys[i]);
    }
  }
  if (!xs.empty() && xs.back() == x) return ys.back();
  return nan;
}

}  // namespace grainlab::analysis
