#pragma once
// Ctrl-C / kill (SIGINT, SIGTERM) as a flag: the runners check it between chunks of steps, write
// a checkpoint and return, so `--resume` can continue. A second signal ends the process at once.
#include <atomic>

namespace grainlab::study {

/// Installs the handlers (once) and returns the flag they set.
const std::atomic<bool>* install_stop_handler();

}  // namespace grainlab::study
