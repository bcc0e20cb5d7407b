#pragma once
// Synthetic triaxial curves with analytic answers, shared by the analysis tests.
#include <cmath>
#include <cstdint>
#include <functional>

#include "analysis/curve.hpp"
#include "core/rng.hpp"

namespace grainlab::analysis::testing {

/// Samples q(ε), p(ε), ε_v(ε) on ε = 0, dε, ..., eps_end.
inline TestCurve sample(const std::function<double(double)>& q, const std::function<double(double)>& p,
                        const std::function<double(double)>& ev, double eps_end, double deps, Loading l) {
  TestCurve c;
  c.name = "synthetic";
  c.loading = l;
  const int n = static_cast<int>(std::lround(eps_end / deps));
  for (int i = 0; i <= n; ++i) {
    const double e = i * deps;
    c.eps_a.push_back(e);
    c.q.push_back(q(e));
    c.p.push_back(p(e));
    c.eps_v.push_back(ev(e));
  }
  c.p0 = c.p.front();
  return c;
}

/// Adds Gaussian noise of standard deviation sd_q to q and sd_p to p'.
inline TestCurve with_noise(TestCurve c, double sd_q, double sd_p, std::uint64_t seed) {
  Rng rng(seed);
  for (std::size_t i = 1; i < c.size(); ++i) {
    c.q[i] += sd_q * rng.normal();
    c.p[i] += sd_p * rng.normal();
  }
  return c;
}

/// x·e^(1−x): 0 at 0, maximum 1 at x = 1.
inline double hump(double x) { return x * std::exp(1.0 - x); }

/// Root of f in [a, b] by bisection (f(a), f(b) of opposite signs).
inline double bisect(const std::function<double(double)>& f, double a, double b) {
  double fa = f(a);
  for (int k = 0; k < 200; ++k) {
    const double m = 0.5 * (a + b), fm = f(m);
    if ((fm < 0) == (fa < 0)) a = m, fa = fm;
    else b = m;
  }
  return 0.5 * (a + b);
}

}  // namespace grainlab::analysis::testing
