#pragma once
// The processes of a parallel run that share one list of independent jobs: a study's tests, or
// the points of a calibration's initial grid (docs/scaling.md). The MPI implementation is
// campaign/mpi_farm.hpp; the study and calibration libraries see only this interface, so they
// (and the Python module) build and run without MPI.
//
// Contract. Every process reads the same input and so knows the same jobs by index. Process 0
// (the coordinator) plans: it runs whatever must come first (index void ratios, critical state
// lines, base specimens), then start(true); the others (workers) wait in wait_for_start().
// The coordinator's run() hands out job indices, one per process at a time, its own included
// (on a thread), in the order given; the workers' serve() runs what it is handed. Each job
// leaves its result in the shared output tree (a test's folder), so what travels back is only a
// short report (a JSON text); the coordinator then reads a remote job's result from its folder.
#include <atomic>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace grainlab::study {

class JobFarm {
 public:
  /// What a job returned, and where it ran.
  struct Report {
    std::string text;  ///< the job's report (JSON, the job's own schema)
    int rank = 0;
    std::string host;
  };
  using Job = std::function<std::string(std::size_t)>;

  virtual ~JobFarm() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  bool coordinator() const { return rank() == 0; }
  /// The host name of every process, by rank.
  virtual const std::vector<std::string>& hosts() const = 0;

  /// Coordinator: the workers may start (go) or must leave (!go: the plan failed; the
  /// coordinator reports why). Called once; the farm calls start(false) itself if never called.
  virtual void start(bool go) = 0;
  /// Worker: waits for start(); true = go.
  virtual bool wait_for_start() = 0;

  /// Coordinator: runs the jobs `order` (indices into `labels`, in this order) over every
  /// process, one job per process at a time, this process's own on a thread. Stops handing out
  /// jobs once *stop is set. `record` (a JSON file; empty: none) is rewritten at every change:
  /// each job's rank, host, pid, state (running / returned, with its report) and times, so that a later run can say
  /// which jobs a lost process was running. Returns each job's report (nullopt: not run).
  /// Called at most once per farm.
  virtual std::vector<std::optional<Report>> run(const std::vector<std::size_t>& order,
                                                 const std::vector<std::string>& labels, const Job& job,
                                                 const std::atomic<bool>* stop,
                                                 const std::filesystem::path& record) = 0;
  /// Worker: runs the jobs the coordinator hands out until it has none left.
  virtual void serve(const Job& job) = 0;
  /// Worker: leaves without running a job (e.g. it cannot see the output tree); the
  /// coordinator prints `why` and gives this process no job.
  virtual void decline(const std::string& why) = 0;
};

}  // namespace grainlab::study
