#include "calibration/optimiser.hpp"

#include <cmath>
#include <limits>
#include <optional>

#include <nlopt.hpp>

namespace grainlab::calibration {

Expected<Algorithm> parse_algorithm(std::string_view name) {
  if (name == "bobyqa") return Algorithm::Bobyqa;
  if (name == "neldermead" || name == "nelder-mead") return Algorithm::NelderMead;
  if (name == "cobyla") return Algorithm::Cobyla;
  if (name == "sbplx" || name == "subplex") return Algorithm::Sbplx;
  return make_error("unknown algorithm '{}' (expected bobyqa, neldermead, cobyla or sbplx)", name);
}

std::string_view algorithm_name(Algorithm a) {
  switch (a) {
    case Algorithm::Bobyqa: return "bobyqa";
    case Algorithm::NelderMead: return "neldermead";
    case Algorithm::Cobyla: return "cobyla";
    case Algorithm::Sbplx: return "sbplx";
  }
  return "?";
}

std::vector<std::string> algorithm_names() { return {"bobyqa", "neldermead", "cobyla", "sbplx"}; }

Expected<void> OptimiserDef::validate() const {
  if (max_evaluations < 1) return make_error("optimiser.max_evaluations must be >= 1, got {}", max_evaluations);
  if (!(xtol >= 0)) return make_error("optimiser.xtol must be >= 0, got {}", xtol);
  if (!(ftol_abs >= 0)) return make_error("optimiser.ftol_abs must be >= 0, got {}", ftol_abs);
  if (!(ftol_rel >= 0)) return make_error("optimiser.ftol_rel must be >= 0, got {}", ftol_rel);
  if (initial_grid < 0 || initial_grid > 50) return make_error("optimiser.initial_grid must be in [0, 50], got {}", initial_grid);
  if (!(initial_step > 0 && initial_step <= 0.5))
    return make_error("optimiser.initial_step must be in (0, 0.5] (unit coordinates), got {}", initial_step);
  return {};
}

namespace {

nlopt::algorithm to_nlopt(Algorithm a) {
  switch (a) {
    case Algorithm::Bobyqa: return nlopt::LN_BOBYQA;
    case Algorithm::NelderMead: return nlopt::LN_NELDERMEAD;
    case Algorithm::Cobyla: return nlopt::LN_COBYLA;
    case Algorithm::Sbplx: return nlopt::LN_SBPLX;
  }
  return nlopt::LN_BOBYQA;
}

std::string result_name(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stop value reached";
    case nlopt::FTOL_REACHED: return "ftol reached";
    case nlopt::XTOL_REACHED: return "xtol reached";
    case nlopt::MAXEVAL_REACHED: return "max evaluations reached";
    case nlopt::MAXTIME_REACHED: return "max time reached";
    default: return fmt::format("nlopt result {}", static_cast<int>(r));
  }
}


// The initial design in unit coordinates: the start point, then the grid in lexicographic
// order (the local search starts at the best of them).
std::vector<std::vector<double>> initial_design_unit(const ParameterSpace& space, const OptimiserDef& def) {
  std::vector<std::vector<double>> points{space.start_unit()};
  if (def.initial_grid < 2) return points;
  const unsigned n = static_cast<unsigned>(space.size());
  const int g = def.initial_grid;
  std::size_t total = 1;
  for (unsigned k = 0; k < n; ++k) total *= static_cast<std::size_t>(g);
  for (std::size_t idx = 0; idx < total; ++idx) {
    std::vector<double> p(n);
    std::size_t rest = idx;
    for (unsigned k = n; k-- > 0;) {
      p[k] = (static_cast<double>(rest % static_cast<std::size_t>(g)) + 0.5) / g;
      rest /= static_cast<std::size_t>(g);
    }
    points.push_back(p);
  }
  return points;
}

}  // namespace

std::vector<std::vector<double>> initial_design(const ParameterSpace& space, const OptimiserDef& def) {
  std::vector<std::vector<double>> x;
  if (def.initial_grid < 2) return x;
  for (const auto& u : initial_design_unit(space, def)) {
    if (x.size() >= static_cast<std::size_t>(std::max(0, def.max_evaluations))) break;
    x.push_back(space.from_unit(u));
  }
  return x;
}

Expected<OptimiseResult> optimise(const ParameterSpace& space, const OptimiserDef& def, EvaluationLog& log,
                                  const Objective& objective,
                                  const std::function<void(const Evaluation&, const Evaluation&)>& on_eval) {
  if (auto r = space.validate(); !r) return r.error();
  if (auto r = def.validate(); !r) return r.error();
  if (log.names() != space.names()) return make_error("the evaluation log's parameters differ from the space's");
  const unsigned n = static_cast<unsigned>(space.size());
  CachedObjective cached(log, objective);
  std::optional<Error> failure;
  std::optional<Evaluation> best;

  auto f = [&](const std::vector<double>& u) -> double {
    const std::vector<double> x = space.from_unit(u);
    auto e = cached(x);
    if (!e) {
      failure = e.error();
      throw nlopt::forced_stop();
    }
    if (!best || e->total < best->total) best = *e;
    if (on_eval) on_eval(*e, *best);
    return e->total;
  };

  const Algorithm alg = def.algorithm;
  std::vector<double> u = space.start_unit();
  double step = def.initial_step;
  if (def.initial_grid >= 2) {
    const int g = def.initial_grid;
    const std::vector<std::vector<double>> points = initial_design_unit(space, def);
    double best_f = std::numeric_limits<double>::infinity();
    std::vector<double> best_u = u;
    for (const auto& p : points) {
      if (cached.sequence().size() >= static_cast<std::size_t>(def.max_evaluations)) break;
      double v = 0;
      try {
        v = f(p);
      } catch (const nlopt::forced_stop&) {
        return *failure;
      }
      if (v < best_f) {
        best_f = v;
        best_u = p;
      }
    }
    u = best_u;
    step = std::min(step, 0.5 / g);
  }
  const int left = def.max_evaluations - static_cast<int>(cached.sequence().size());
  OptimiseResult out;
  if (left <= 0) {
    out.stop_reason = "max evaluations reached (initial design)";
  } else {
    nlopt::opt opt(to_nlopt(alg), n);
    opt.set_lower_bounds(std::vector<double>(n, 0.0));
    opt.set_upper_bounds(std::vector<double>(n, 1.0));
    opt.set_maxeval(left);  // every value counts, replayed ones included
    opt.set_xtol_abs(def.xtol);
    if (def.ftol_abs > 0) opt.set_ftol_abs(def.ftol_abs);
    if (def.ftol_rel > 0) opt.set_ftol_rel(def.ftol_rel);
    if (def.stop_value >= 0) opt.set_stopval(def.stop_value);
    opt.set_initial_step(step);
    struct Ctx {
      std::function<double(const std::vector<double>&)> fn;
    } ctx{f};
    opt.set_min_objective(
        [](const std::vector<double>& x, std::vector<double>&, void* data) -> double {
          return static_cast<Ctx*>(data)->fn(x);
        },
        &ctx);
    double fmin = 0;
    try {
      const nlopt::result r = opt.optimize(u, fmin);
      out.stop_reason = result_name(r);
    } catch (const nlopt::forced_stop&) {
      if (failure) return *failure;
      out.stop_reason = "forced stop";
    } catch (const nlopt::roundoff_limited&) {
      out.stop_reason = "round-off limited";
    } catch (const std::exception& e) {
      if (failure) return *failure;
      if (!best) return make_error("optimiser ({}): {}", algorithm_name(alg), e.what());
      out.stop_reason = fmt::format("stopped: {}", e.what());
    }
  }
  if (failure) return *failure;
  if (!best) return make_error("the optimiser made no evaluation");
  out.best_x = best->x;
  out.best_total = best->total;
  out.best_index = best->index;
  out.sequence = cached.sequence();
  out.evaluations = out.sequence.size();
  out.computed = cached.calls();
  out.replayed = cached.replayed();
  return out;
}

}  // namespace grainlab::calibration
