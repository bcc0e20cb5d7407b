#include "study/interrupt.hpp"

#include <csignal>
#include <cstdlib>

#include <unistd.h>

namespace grainlab::study {
namespace {
std::atomic<bool> stop_flag{false};
extern "C" void on_signal(int sig) {
  if (stop_flag.exchange(true)) {
    // A second signal: leave at once (write() is async-signal-safe; fmt is not).
    static const char msg[] = "\ngrainlab: second signal: exiting now; work since the last checkpoint is lost\n";
    const auto n = ::write(2, msg, sizeof msg - 1);
    (void)n;
    std::_Exit(128 + sig);
  }
  static const char msg[] =
      "\ngrainlab: stopping at the next check (a checkpoint where one exists); a second signal exits at once\n";
  const auto n = ::write(2, msg, sizeof msg - 1);
  (void)n;
}
}  // namespace

const std::atomic<bool>* install_stop_handler() {
  static const bool installed = [] {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    return true;
  }();
  (void)installed;
  return &stop_flag;
}

}  // namespace grainlab::study
