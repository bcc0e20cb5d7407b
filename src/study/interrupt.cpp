#include "study/interrupt.hpp"

#include <csignal>
#include <cstdlib>

namespace grainlab::study {
namespace {
std::atomic<bool> stop_flag{false};
extern "C" void on_signal(int sig) {
  if (stop_flag.exchange(true)) std::_Exit(128 + sig);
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
