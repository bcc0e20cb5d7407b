// grainlab: the virtual triaxial laboratory (see README.md). This file only wires subcommands.
#include <cstdio>
#include <exception>

#include <fmt/core.h>

#include "cli/command.hpp"
#include "core/version.hpp"

namespace grainlab::cli {

int& selected_exit_code() {
  static int code = exit_ok;
  return code;
}

void register_command(CLI::App& /*app*/, CLI::App* sub, CommandRunner run) {
  sub->callback([run = std::move(run)] { selected_exit_code() = run(); });
}

}  // namespace grainlab::cli

int main(int argc, char** argv) {
  using namespace grainlab::cli;
  CLI::App app{"grainlab: a virtual triaxial laboratory for granular materials (DEM)"};
  app.set_version_flag("--version", std::string("grainlab ") + grainlab::version_string + " (" +
                                        grainlab::git_revision + ")");
  app.require_subcommand(1);
  add_demo_command(app);
  add_bench_command(app);
  add_grading_command(app);
  add_shape_command(app);
  add_prepare_command(app);
  add_analyze_command(app);
  add_report_command(app);
  add_triaxial_command(app);
  add_study_command(app);
  add_calibrate_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : exit_bad_input;
  } catch (const std::exception& e) {
    fmt::print(stderr, "grainlab: error: {}\n", e.what());
    return exit_failure;
  }
  return selected_exit_code();
}
