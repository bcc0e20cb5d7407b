#pragma once
// The optimiser loop: a bounded, derivative-free local optimiser from NLopt (BOBYQA by default;
// Nelder–Mead, COBYLA or Sbplx on request) run in the unit cube of a ParameterSpace. Every
// function value goes through a CachedObjective, so a resumed run replays its log and the
// optimiser retraces its path without recomputing (the NLopt local algorithms used here are
// deterministic).
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "calibration/eval_log.hpp"
#include "calibration/parameters.hpp"
#include "core/expected.hpp"

namespace grainlab::calibration {

enum class Algorithm { Bobyqa, NelderMead, Cobyla, Sbplx };
Expected<Algorithm> parse_algorithm(std::string_view name);  ///< bobyqa | neldermead | cobyla | sbplx
std::string_view algorithm_name(Algorithm a);
std::vector<std::string> algorithm_names();

struct OptimiserDef {
  Algorithm algorithm = Algorithm::Bobyqa;
  int max_evaluations = 40;      ///< budget of objective values, replayed ones included
  double xtol = 1e-3;            ///< stop when a step changes every unit coordinate by less than this [-]
  double ftol_abs = 0;           ///< stop when a step changes the misfit by less than this (0: off)
  double ftol_rel = 0;           ///< ... by less than this fraction (0: off)
  double initial_step = 0.15;    ///< first step in unit coordinates [-] (BOBYQA: initial trust radius)
  double stop_value = -1;        ///< stop as soon as the misfit is ≤ this (< 0: off)
  /// Initial design: before the local optimiser, the start point and a full grid of
  /// initial_grid points per parameter (unit coordinates (k + ½)/initial_grid) are evaluated, and
  /// the local optimiser starts from the best of them with a first step of ½/initial_grid
  /// (when that is smaller than initial_step). Guards against a local valley or noise near a
  /// poor start. 0 or 1: off.
  int initial_grid = 0;
  Expected<void> validate() const;
};

struct OptimiseResult {
  std::vector<double> best_x;    ///< physical values
  double best_total = 0;
  std::size_t best_index = 0;    ///< its index in the log
  std::size_t evaluations = 0;   ///< objective values used in this run (replayed included)
  std::size_t computed = 0;      ///< of which really computed
  std::size_t replayed = 0;      ///< of which answered from the log
  std::string stop_reason;       ///< NLopt's result ("xtol reached", "max evaluations", ...)
  std::vector<Evaluation> sequence;  ///< every value in call order
};

/// The initial design's points (physical values) in the order optimise() evaluates them: the
/// start point and the grid, at most max_evaluations; none when initial_grid < 2. Independent
/// of each other, so an MPI calibration evaluates them in parallel before optimise() (which then
/// finds them computed). The local optimisers (BOBYQA, Nelder–Mead, COBYLA, Sbplx) ask for one
/// point at a time, each depending on the last: they run on one process.
std::vector<std::vector<double>> initial_design(const ParameterSpace& space, const OptimiserDef& def);

/// Minimises `objective` (physical parameters) over the space with the log as cache.
/// `on_eval` (optional) is called after every value with the evaluation and the best so far.
Expected<OptimiseResult> optimise(const ParameterSpace& space, const OptimiserDef& def, EvaluationLog& log,
                                  const Objective& objective,
                                  const std::function<void(const Evaluation&, const Evaluation&)>& on_eval = {});

}  // namespace grainlab::calibration
