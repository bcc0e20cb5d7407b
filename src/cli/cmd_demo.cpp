#include "cli/command.hpp"
namespace grainlab::cli {
void add_demo_command(CLI::App& app) {
  auto* sub = app.add_subcommand("demo", "(in progress)");
  register_command(app, sub, [] { return exit_failure; });
}
}  // namespace grainlab::cli
