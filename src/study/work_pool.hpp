#pragma once
// The one way the study runs independent jobs in parallel (index void ratio requests, the drained
// tests of critical state lines, a study's tests): `workers` threads take the items of `order` in
// turn; a set stop flag lets the running jobs finish and starts no new one. Each job writes only
// to its own item, so the jobs need no lock.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <mutex>
#include <thread>
#include <vector>

namespace grainlab::study {

template <class Job>
void run_in_parallel(const std::vector<std::size_t>& order, int workers, const std::atomic<bool>* stop, Job&& job) {
  std::mutex m;
  std::size_t next = 0;
  auto work = [&] {
    for (;;) {
      std::size_t k;
      {
        std::lock_guard<std::mutex> lock(m);
        if (next >= order.size() || (stop && stop->load())) return;
        k = order[next++];
      }
      job(k);
    }
  };
  std::vector<std::thread> pool;
  const int n = std::max(1, std::min<int>(workers, static_cast<int>(order.size())));
  for (int j = 0; j < n; ++j) pool.emplace_back(work);
  for (auto& t : pool) t.join();
}

}  // namespace grainlab::study
