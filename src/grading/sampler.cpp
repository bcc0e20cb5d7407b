// Number-based sampling of a mass-based grading (see sampler.hpp for the method).
#include "grading/sampler.hpp"

#include <algorithm>
#include <cmath>

namespace grainlab::grading {
namespace {

// Number weight of each segment of the target: ∫ (dP/dln d) · d⁻³ dln d, sizes scaled by d_min.
struct NumberCdf {
  std::vector<double> a, L, cum;  // segment start [m], log-width, cumulative weight after it
  double total = 0;
};

NumberCdf number_cdf(const GradingCurve& c) {
  NumberCdf n;
  const auto& d = c.diameters();
  const auto& p = c.passing();
  const double d0 = d.front();
  double cum = 0;
  for (std::size_t i = 1; i < d.size(); ++i) {
    const double L = std::log(d[i] / d[i - 1]);
    const double s = d0 / d[i - 1];
    // ΔP/L · ∫_0^L e^{−3t} dt · (d0/a)³ = ΔP · (d0/a)³ · (1 − e^{−3L}) / (3L)
    const double w = (p[i] - p[i - 1]) * s * s * s * (-std::expm1(-3.0 * L)) / (3.0 * L);
    cum += w;
    n.a.push_back(d[i - 1]);
    n.L.push_back(L);
    n.cum.push_back(cum);
  }
  n.total = cum;
  return n;
}

double quantile(const NumberCdf& n, double u) {
  const double target = std::clamp(u, 0.0, 1.0) * n.total;
  auto it = std::lower_bound(n.cum.begin(), n.cum.end(), target);
  if (it == n.cum.end()) --it;
  std::size_t i = static_cast<std::size_t>(it - n.cum.begin());
  // Skip empty (flat) segments.
  while (i + 1 < n.cum.size() && n.cum[i] == (i == 0 ? 0.0 : n.cum[i - 1])) ++i;
  const double lo = i == 0 ? 0.0 : n.cum[i - 1];
  const double w = n.cum[i] - lo;
  const double q = w > 0 ? std::clamp((target - lo) / w, 0.0, 1.0) : 0.0;
  // Solve (1 − e^{−3x}) = q (1 − e^{−3L}) for x = ln(d/a).
  const double x = -std::log1p(q * std::expm1(-3.0 * n.L[i])) / 3.0;
  return n.a[i] * std::exp(std::min(x, n.L[i]));
}

}  // namespace

Expected<SamplingMethod> parse_sampling_method(std::string_view name) {
  if (name == "mass-balanced" || name == "mass_balanced") return SamplingMethod::MassBalanced;
  if (name == "stratified") return SamplingMethod::Stratified;
  if (name == "random") return SamplingMethod::Random;
  return make_error("unknown sampling method '{}': expected 'mass-balanced', 'stratified' or 'random'",
                    name);
}

std::string_view sampling_method_name(SamplingMethod m) {
  switch (m) {
    case SamplingMethod::MassBalanced: return "mass-balanced";
    case SamplingMethod::Stratified: return "stratified";
    case SamplingMethod::Random: break;
  }
  return "random";
}

double number_passing_at(const GradingCurve& target, double d_m) {
  const auto& d = target.diameters();
  if (!(d_m > d.front())) return 0.0;
  if (d_m >= d.back()) return 1.0;
  const NumberCdf n = number_cdf(target);
  const auto it = std::upper_bound(d.begin(), d.end(), d_m);
  const std::size_t i = static_cast<std::size_t>(it - d.begin()) - 1;  // segment index
  const double lo = i == 0 ? 0.0 : n.cum[i - 1];
  const double w = n.cum[i] - lo;
  const double x = std::log(d_m / d[i]);
  const double frac = std::expm1(-3.0 * x) / std::expm1(-3.0 * n.L[i]);
  return (lo + w * frac) / n.total;
}

double number_quantile(const GradingCurve& target, double u) { return quantile(number_cdf(target), u); }

std::vector<double> sample_diameters(const GradingCurve& target, std::size_t count, Rng& rng,
                                     SamplerOptions opt) {
  std::vector<double> out;
  out.reserve(count);
  const NumberCdf n = number_cdf(target);
  const double inv = count > 0 ? 1.0 / static_cast<double>(count) : 0.0;
  for (std::size_t k = 0; k < count; ++k) {
    const double u = opt.method == SamplingMethod::Random
                         ? rng.uniform()
                         : (static_cast<double>(k) + rng.uniform()) * inv;
    out.push_back(quantile(n, u));
  }
  if (opt.method == SamplingMethod::MassBalanced && count > 0) {
    // out is increasing (stratified quantiles). Fixed point of d_k = Q_m(C_{k-1} + w_k ΔC_k).
    const double jitter = std::clamp(opt.jitter, 0.0, 1.0);
    std::vector<double> w(count, 0.5);
    if (jitter > 0)
      for (auto& x : w) x = 0.5 + jitter * (rng.uniform() - 0.5);
    const double dref = target.d_max();
    const std::vector<double> start = out;
    bool converged = false;
    for (int it = 0; it < 300 && !converged; ++it) {
      double S = 0;
      for (double d : out) S += (d / dref) * (d / dref) * (d / dref);
      double c = 0, change = 0;
      for (std::size_t k = 0; k < count; ++k) {
        const double r = out[k] / dref;
        const double dc = r * r * r / S;
        const double dn = target.diameter_at(std::min(1.0, c + w[k] * dc));
        c += dc;
        const double upd = 0.5 * (out[k] + dn);  // damped
        change = std::max(change, std::abs(upd - out[k]) / out[k]);
        out[k] = upd;
      }
      converged = change < 1e-12;
    }
    // The fixed point need not be unique (a very wide grading with few spheres): never return
    // a set worse than the stratified start.
    if (!converged && max_passing_difference(target, start) < max_passing_difference(target, out))
      out = start;
  }
  // Seeded Fisher–Yates: the order carries no size information.
  for (std::size_t i = out.size(); i > 1; --i) {
    const auto j = static_cast<std::size_t>(rng.next_u64() % i);
    std::swap(out[i - 1], out[j]);
  }
  return out;
}

SampleReport sample_specimen(const GradingCurve& target, std::size_t count, std::uint64_t seed,
                             SamplerOptions opt) {
  Rng rng(seed);
  SampleReport r;
  r.diameters_m = sample_diameters(target, count, rng, opt);
  r.realised = realised_characteristics(r.diameters_m);
  r.max_passing_error = max_passing_difference(target, r.diameters_m);
  return r;
}

}  // namespace grainlab::grading
