// The MPI job farm. Messages are short texts (JSON) on MPI_COMM_WORLD with three tags: START
// (coordinator → worker: "go" or "leave"), READY (worker → coordinator: the report of the job
// it finished, if any, or why it declines) and JOB (coordinator → worker: the next job's index,
// or -1: none left). Every wait is an MPI_Iprobe loop with a sleep, never a blocking receive:
// Open MPI's blocking calls spin, and a worker waits minutes while the coordinator computes
// index void ratios, or hours for the job in flight on its own thread; spinning would take a
// core from the tests. Only the coordinator's main thread calls MPI (MPI_THREAD_FUNNELED).
#include "campaign/mpi_farm.hpp"

#include <cstdlib>

bool grainlab::campaign::launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

#ifndef GRAINLAB_HAVE_MPI

namespace grainlab::campaign {

bool built_with_mpi() { return false; }

Expected<std::unique_ptr<study::JobFarm>> open_mpi_farm(int*, char***) {
  if (launched_by_mpi())
    return make_error("an MPI launcher started this grainlab, but it was built without MPI (install libopenmpi-dev "
                      "and rebuild: scripts/setup.sh); run it without mpirun");
  return std::unique_ptr<study::JobFarm>();
}

}  // namespace grainlab::campaign

#else

#include <mpi.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>

#include <algorithm>
#include <chrono>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "core/output_dir.hpp"
#include "io/provenance.hpp"

namespace grainlab::campaign {
namespace {

using nlohmann::json;

enum Tag : int { tag_start = 1, tag_ready = 2, tag_job = 3, tag_bye = 4 };

void send_text(const std::string& s, int to, int tag) {
  MPI_Send(s.data(), static_cast<int>(s.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

// The next message with `tag` from `from` (MPI_ANY_SOURCE: anyone), polled; `idle` runs between
// polls. The pause grows to 20 ms: jobs last seconds to hours, so latency does not matter.
std::string receive_text(int from, int tag, int* source, const std::function<void()>& idle = {}) {
  MPI_Status st;
  int flag = 0;
  int pause_us = 100;
  for (;;) {
    MPI_Iprobe(from, tag, MPI_COMM_WORLD, &flag, &st);
    if (flag) break;
    if (idle) idle();
    std::this_thread::sleep_for(std::chrono::microseconds(pause_us));
    pause_us = std::min(2 * pause_us, 20000);
  }
  int n = 0;
  MPI_Get_count(&st, MPI_CHAR, &n);
  std::string s(static_cast<std::size_t>(n), '\0');
  MPI_Recv(s.data(), n, MPI_CHAR, st.MPI_SOURCE, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  if (source) *source = st.MPI_SOURCE;
  return s;
}

class MpiFarm final : public study::JobFarm {
 public:
  MpiFarm(int rank, int size, std::vector<std::string> hosts, std::vector<long> pids)
      : rank_(rank), size_(size), hosts_(std::move(hosts)), pids_(std::move(pids)) {}

  ~MpiFarm() override {
    // A coordinator that stops before it planned, or after it released the workers but before
    // it handed out jobs, still lets them go, so that no process waits forever.
    if (coordinator()) {
      if (!started_) start(false);
      else if (!ran_)
        for (int r = 1; r < size_; ++r) send_text("-1", r, tag_job);
      for (int r = 1; r < size_; ++r) send_text("bye", r, tag_bye);
    } else {
      // MPI_Finalize waits for every process and spins while it waits (a sixth of a core
      // here); a worker done early (a calibration's optimiser runs on rank 0 alone for hours)
      // waits for rank 0's word in a polled receive instead.
      receive_text(0, tag_bye, nullptr);
    }
    MPI_Finalize();
  }

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  const std::vector<std::string>& hosts() const override { return hosts_; }

  void start(bool go) override {
    if (!coordinator() || started_) return;
    started_ = true;
    for (int r = 1; r < size_; ++r) send_text(go ? "go" : "leave", r, tag_start);
  }

  bool wait_for_start() override { return receive_text(0, tag_start, nullptr) == "go"; }

  void decline(const std::string& why) override { send_text(json{{"decline", why}}.dump(), 0, tag_ready); }

  void serve(const Job& job) override {
    send_text(json{{"ready", true}}.dump(), 0, tag_ready);
    for (;;) {
      const long k = std::stol(receive_text(0, tag_job, nullptr));
      if (k < 0) return;
      const std::string report = job(static_cast<std::size_t>(k));
      send_text(json{{"job", k}, {"report", report}}.dump(), 0, tag_ready);
    }
  }

  std::vector<std::optional<Report>> run(const std::vector<std::size_t>& order, const std::vector<std::string>& labels,
                                         const Job& job, const std::atomic<bool>* stop,
                                         const std::filesystem::path& record) override;

 private:
  int rank_, size_;
  std::vector<std::string> hosts_;
  std::vector<long> pids_;
  bool started_ = false, ran_ = false;
};

std::vector<std::optional<study::JobFarm::Report>> MpiFarm::run(const std::vector<std::size_t>& order,
                                                                const std::vector<std::string>& labels, const Job& job,
                                                                const std::atomic<bool>* stop,
                                                                const std::filesystem::path& record) {
  if (!started_) start(true);
  ran_ = true;
  std::mutex m;  // guards queue, out, rec, in_flight
  std::deque<std::size_t> queue(order.begin(), order.end());
  std::vector<std::optional<Report>> out(labels.size());
  std::map<std::size_t, int> in_flight;  // job → rank
  json rec = {{"schema", "grainlab.campaign/1"}, {"started_utc", io::utc_now()}, {"processes", size_},
              {"hosts", hosts_}, {"pids", pids_}, {"jobs", json::object()}};
  // The record is rewritten at every change (atomically: a kill leaves the last whole one).
  auto note = [&](std::size_t k, int r, const char* state, const std::string* report) {
    json& j = rec["jobs"][labels[k]];
    j["rank"] = r;
    j["host"] = hosts_[static_cast<std::size_t>(r)];
    j["pid"] = pids_[static_cast<std::size_t>(r)];
    j["state"] = state;
    j[report ? "ended_utc" : "started_utc"] = io::utc_now();
    if (report) {
      try {
        j["report"] = json::parse(*report);
      } catch (const std::exception&) {
        j["report"] = *report;
      }
    }
    if (!record.empty())
      if (auto w = write_text_file_atomic(record, rec.dump(1)); !w)
        fmt::print(stderr, "grainlab: campaign record: {}\n", w.error().message);
  };
  auto next = [&](int r) -> std::optional<std::size_t> {
    std::lock_guard<std::mutex> lock(m);
    if (queue.empty() || (stop && stop->load())) return std::nullopt;
    const std::size_t k = queue.front();
    queue.pop_front();
    in_flight[k] = r;
    note(k, r, "running", nullptr);
    return k;
  };
  auto finish = [&](std::size_t k, int r, const std::string& report) {
    std::lock_guard<std::mutex> lock(m);
    out[k] = Report{report, r, hosts_[static_cast<std::size_t>(r)]};
    in_flight.erase(k);
    note(k, r, "returned", &report);
  };
  std::thread local([&] {
    while (auto k = next(0)) finish(*k, 0, job(*k));
  });
  // Once stopped (SIGINT/SIGTERM, or mpirun ending the run because a process died), say which
  // jobs are still running where: the record holds the same, for --resume (a job whose process
// never reported back stays "running" there).
  bool told = false;
  auto idle = [&] {
    if (told || !stop || !stop->load()) return;
    told = true;
    std::lock_guard<std::mutex> lock(m);
    for (const auto& [k, r] : in_flight) {
      const std::size_t ru = static_cast<std::size_t>(r);
      // A process on this host can be asked whether it still exists; mpirun stops the run when
      // one dies (kill -9, out of memory), so the one that is gone is the one that was lost.
      const bool gone = hosts_[ru] == hosts_[0] && ::kill(static_cast<pid_t>(pids_[ru]), 0) != 0 && errno == ESRCH;
      if (gone)
        fmt::print(stderr, "grainlab: rank {} ({}, pid {}) is gone: its test {} is lost since its last checkpoint; "
                           "--resume finishes it and whatever else is missing\n", r, hosts_[ru], pids_[ru], labels[k]);
      else
        fmt::print(stderr, "grainlab: stopping: {} is running on rank {} ({}, pid {})\n", labels[k], r, hosts_[ru],
                   pids_[ru]);
    }
  };
  std::set<int> active;
  for (int r = 1; r < size_; ++r) active.insert(r);
  while (!active.empty()) {
    int from = 0;
    const json msg = json::parse(receive_text(MPI_ANY_SOURCE, tag_ready, &from, idle));
    if (msg.contains("decline")) {
      fmt::print(stderr, "grainlab: rank {} ({}) runs no job: {}\n", from, hosts_[static_cast<std::size_t>(from)],
                 msg["decline"].get<std::string>());
      active.erase(from);
      continue;
    }
    if (msg.contains("job")) finish(msg["job"].get<std::size_t>(), from, msg["report"].get<std::string>());
    if (auto k = next(from)) {
      send_text(std::to_string(*k), from, tag_job);
    } else {
      send_text("-1", from, tag_job);
      active.erase(from);
    }
  }
  local.join();
  return out;
}

}  // namespace

bool built_with_mpi() { return true; }

Expected<std::unique_ptr<study::JobFarm>> open_mpi_farm(int* argc, char*** argv) {
  if (!launched_by_mpi()) return std::unique_ptr<study::JobFarm>();
  int provided = 0;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
    return make_error("MPI_Init_thread failed");
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  constexpr int host_chars = 256;
  char host[host_chars] = {0};
  if (gethostname(host, host_chars - 1) != 0) host[0] = 0;
  std::vector<char> all(static_cast<std::size_t>(host_chars) * static_cast<std::size_t>(size));
  MPI_Allgather(host, host_chars, MPI_CHAR, all.data(), host_chars, MPI_CHAR, MPI_COMM_WORLD);
  long pid = static_cast<long>(getpid());
  std::vector<long> pids(static_cast<std::size_t>(size));
  MPI_Allgather(&pid, 1, MPI_LONG, pids.data(), 1, MPI_LONG, MPI_COMM_WORLD);
  std::vector<std::string> hosts;
  for (int r = 0; r < size; ++r) hosts.emplace_back(all.data() + static_cast<std::size_t>(r) * host_chars);
  return std::unique_ptr<study::JobFarm>(std::make_unique<MpiFarm>(rank, size, std::move(hosts), std::move(pids)));
}

}  // namespace grainlab::campaign

#endif
