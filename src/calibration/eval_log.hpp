#pragma once
// The append-only evaluation log of a calibration (JSON lines, one object per line):
//
//   {"schema":"grainlab.calibration-log/1","parameters":["mu","kn_N_per_m"],"objective":"<hex>"}   (header)
//   {"index":0,"params":{"mu":0.45,"kn_N_per_m":3e7},"total":0.012,"terms":{"drained_q":0.05,...},
//    "ok":true,"wall_time_s":41.2,"folder":"evals/3f2a...","utc":"2026-12-13T06:01:02Z"}
//
// Every evaluation is appended (and flushed) as soon as it is known, so a stopped calibration
// loses at most the evaluation in progress. Reopening the log replays it: CachedObjective answers
// every logged parameter vector from the log without calling the objective. Parameter values are
// matched exactly (bit for bit): JSON numbers are written in the shortest form that reads back
// as the same double, and the optimisers are deterministic, so a resumed run proposes the same
// points again and finds them all in the log.
//
// "objective" fingerprints everything that defines the misfit (lab data, specimens, numerics,
// grid, weights): a log is only replayed by a calibration with the same fingerprint.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "core/expected.hpp"

namespace grainlab::calibration {

struct Evaluation {
  std::size_t index = 0;                 ///< order in the log
  std::vector<double> x;                 ///< parameter values, in the log's parameter order
  double total = 0;                      ///< the misfit
  std::map<std::string, double> terms;   ///< its terms (names: docs/calibration.md)
  bool ok = true;                        ///< false: the evaluation failed (not replayed)
  std::string error;                     ///< why it failed
  double wall_time_s = 0;
  std::string folder;                    ///< where its files are (relative to the calibration dir)
  std::string utc;
  bool replayed = false;                 ///< answered from the log in this run (not written)
};

/// The value an objective returns for one parameter vector.
struct ObjectiveValue {
  double total = 0;
  std::map<std::string, double> terms;
  std::string folder;
};

class EvaluationLog {
 public:
  /// Opens (creating if absent) the log at `path` for the given parameter names and objective
  /// fingerprint; an existing log is read and must have the same names and fingerprint. A torn
  /// last line (an interrupted write) is ignored; any other bad line is an error naming the line.
  static Expected<EvaluationLog> open(const std::filesystem::path& path, std::vector<std::string> names,
                                      std::string fingerprint);

  /// The successful logged evaluation with exactly these values, or nullptr.
  const Evaluation* find(std::span<const double> x) const;
  /// Appends one evaluation (index set here) and flushes it to disk.
  Expected<void> append(Evaluation e);

  const std::vector<Evaluation>& entries() const { return entries_; }
  const std::vector<std::string>& names() const { return names_; }
  const std::filesystem::path& path() const { return path_; }
  /// Lines that were ignored when the log was read (a torn last line).
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  std::filesystem::path path_;
  std::vector<std::string> names_;
  std::string fingerprint_;
  std::vector<Evaluation> entries_;
  std::map<std::vector<std::uint64_t>, std::size_t> by_bits_;
  std::vector<std::string> warnings_;
};

/// Exact key of a parameter vector (the bit patterns of the doubles).
std::vector<std::uint64_t> bits_key(std::span<const double> x);

/// The objective as the optimiser sees it: physical parameter values → misfit.
using Objective = std::function<Expected<ObjectiveValue>(std::span<const double> x)>;

/// An objective behind the log: logged points are answered from the log (calls() does not
/// count them); new points are computed, timed and appended. A failed evaluation is logged with
/// ok = false and returned as an error.
class CachedObjective {
 public:
  CachedObjective(EvaluationLog& log, Objective fn) : log_(log), fn_(std::move(fn)) {}
  Expected<Evaluation> operator()(std::span<const double> x);
  std::size_t calls() const { return calls_; }          ///< real objective calls
  std::size_t replayed() const { return replayed_; }    ///< answered from the log
  /// Every evaluation of this run in call order (replayed ones included).
  const std::vector<Evaluation>& sequence() const { return sequence_; }

 private:
  EvaluationLog& log_;
  Objective fn_;
  std::size_t calls_ = 0, replayed_ = 0;
  std::vector<Evaluation> sequence_;
};

}  // namespace grainlab::calibration
