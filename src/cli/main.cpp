// grainlab: the virtual triaxial laboratory (see README.md). This file only wires subcommands.
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <thread>

#include <fmt/core.h>

#include "campaign/mpi_farm.hpp"
#include "cli/command.hpp"
#include "core/text.hpp"
#include "core/version.hpp"

namespace grainlab::cli {

int& selected_exit_code() {
  static int code = exit_ok;
  return code;
}

int max_threads() {
  const unsigned cores = std::thread::hardware_concurrency();
  return 4 * static_cast<int>(cores > 0 ? cores : 1);
}

namespace {
// Reads all of `v` with `parse` (std::stol, std::stod): false when it is not one whole number.
template <class T, class Parse>
bool parse_whole(const std::string& v, Parse parse, T& out) {
  std::size_t used = 0;
  try {
    out = parse(v, &used);
  } catch (const std::exception&) {
    return false;
  }
  return !v.empty() && used == v.size();
}
}  // namespace

CLI::Validator thread_count(int min) {
  return CLI::Validator(
      [min](std::string& v) -> std::string {
        long n = 0;
        if (!parse_whole(v, [](const std::string& t, std::size_t* u) { return std::stol(t, u); }, n))
          return fmt::format("expected an integer, got '{}'", v);
        if (n < min || n > max_threads())
          return fmt::format("expected an integer in [{}, {}] (4 x this machine's cores), got {}", min, max_threads(), n);
        return {};
      },
      fmt::format("INT in [{}, {}]", min, max_threads()));
}

CLI::Validator positive_number() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        double x = 0;
        if (!parse_whole(v, [](const std::string& t, std::size_t* u) { return std::stod(t, u); }, x))
          return fmt::format("expected a number, got '{}'", v);
        if (!(x > 0) || !std::isfinite(x)) return fmt::format("expected a finite number > 0, got {}", v);
        return {};
      },
      "NUMBER > 0");
}

namespace {
study::JobFarm*& farm_slot() {
  static study::JobFarm* farm = nullptr;
  return farm;
}
}  // namespace

study::JobFarm* job_farm() { return farm_slot(); }
void set_job_farm(study::JobFarm* farm) { farm_slot() = farm; }

void register_command(CLI::App& /*app*/, CLI::App* sub, CommandRunner run) {
  sub->callback([sub, run = std::move(run)] {
    // Several processes of one MPI run would each do the whole command, into the same files.
    const study::JobFarm* farm = job_farm();
    const std::string name = sub->get_name();
    if (farm && farm->size() > 1 && name != "study" && name != "calibrate") {
      if (farm->coordinator())
        fmt::print(stderr, "grainlab {}: runs in one process; only study and calibrate run over MPI ({} processes "
                           "here): run it without mpirun\n", name, farm->size());
      selected_exit_code() = exit_bad_input;
      return;
    }
    selected_exit_code() = run();
  });
}

}  // namespace grainlab::cli

int main(int argc, char** argv) {
  using namespace grainlab::cli;
  CLI::App app{"grainlab: a virtual triaxial laboratory for granular materials (DEM)"};
  app.set_version_flag("--version", std::string("grainlab ") + grainlab::version_string + " (" +
                                        grainlab::git_revision + ")");
  app.require_subcommand(1);
  // MPI starts only under an MPI launcher (mpirun, srun), before the arguments are read.
  auto farm = grainlab::campaign::open_mpi_farm(&argc, &argv);
  if (!farm) {
    fmt::print(stderr, "grainlab: {}\n", farm.error().message);
    return exit_bad_input;
  }
  set_job_farm(farm->get());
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
  // A first word that is no subcommand: say so (CLI11 alone reports "A subcommand is required").
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
      known = known || sub->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      fmt::print(stderr, "grainlab: unknown subcommand '{}'; expected one of: {} (grainlab --help)\n",
                 grainlab::printable(argv[1], 80), names);
      return exit_bad_input;
    }
  }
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
