#include "cli/command.hpp"
namespace grainlab::cli {
void add_bench_command(CLI::App& app) {
  auto* sub = app.add_subcommand("bench", "(in progress)");
  register_command(app, sub, [] { return exit_failure; });
}
}  // namespace grainlab::cli
