#include "calibration/parameters.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace grainlab::calibration {

Expected<void> ParameterSpace::validate() const {
  if (params.empty()) return make_error("no parameter to fit: give at least one [parameters.NAME] table");
  std::set<std::string> seen;
  for (const auto& p : params) {
    const std::string where = p.origin.empty() ? std::string("parameter") : p.origin;
    if (p.name.empty()) return make_error("{}: a parameter has no name", where);
    if (!seen.insert(p.name).second) return make_error("{}: parameter '{}' given twice", where, p.name);
    if (!std::isfinite(p.lo) || !std::isfinite(p.hi))
      return make_error("{}: parameters.{}: bounds must be finite, got lo = {}, hi = {}", where, p.name, p.lo, p.hi);
    if (!(p.lo < p.hi))
      return make_error("{}: parameters.{}: expected lo < hi, got lo = {} >= hi = {} (bounds inverted or empty)",
                        where, p.name, p.lo, p.hi);
    if (p.log && !(p.lo > 0))
      return make_error("{}: parameters.{}: log = true needs lo > 0, got lo = {}", where, p.name, p.lo);
    if (p.start && !(*p.start >= p.lo && *p.start <= p.hi))
      return make_error("{}: parameters.{}: expected start in [{}, {}], got {}", where, p.name, p.lo, p.hi, *p.start);
  }
  return {};
}

double ParameterSpace::from_unit(std::size_t k, double u) const {
  const auto& p = params[k];
  u = std::clamp(u, 0.0, 1.0);
  if (u == 0.0) return p.lo;  // the bounds exactly, whatever the round-off of exp/log
  if (u == 1.0) return p.hi;
  if (p.log) return std::exp(std::log(p.lo) + u * (std::log(p.hi) - std::log(p.lo)));
  return p.lo + u * (p.hi - p.lo);
}

double ParameterSpace::to_unit(std::size_t k, double x) const {
  const auto& p = params[k];
  if (p.log) return (std::log(x) - std::log(p.lo)) / (std::log(p.hi) - std::log(p.lo));
  return (x - p.lo) / (p.hi - p.lo);
}

std::vector<double> ParameterSpace::from_unit(std::span<const double> u) const {
  std::vector<double> x(u.size());
  for (std::size_t k = 0; k < u.size(); ++k) x[k] = from_unit(k, u[k]);
  return x;
}

std::vector<double> ParameterSpace::to_unit(std::span<const double> x) const {
  std::vector<double> u(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) u[k] = to_unit(k, x[k]);
  return u;
}

std::vector<double> ParameterSpace::start_unit() const {
  std::vector<double> u(params.size(), 0.5);
  for (std::size_t k = 0; k < params.size(); ++k)
    if (params[k].start) u[k] = std::clamp(to_unit(k, *params[k].start), 0.0, 1.0);
  return u;
}

std::vector<std::string> ParameterSpace::names() const {
  std::vector<std::string> n;
  for (const auto& p : params) n.push_back(p.name);
  return n;
}

int ParameterSpace::find(const std::string& name) const {
  for (std::size_t k = 0; k < params.size(); ++k)
    if (params[k].name == name) return static_cast<int>(k);
  return -1;
}

}  // namespace grainlab::calibration
