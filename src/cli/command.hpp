#pragma once
// The grainlab command line: one executable, one subcommand per file (cmd_<name>.cpp).
//
// Conventions every subcommand keeps (scripts depend on them):
//   --json      results as ONE JSON document on stdout; progress and logs go to stderr
//   -o DIR      where files go
//   exit code   0 only on success; 1 for a failed run, 2 for bad input (usage, config, data)
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "study/job_farm.hpp"

namespace grainlab::cli {

/// Exit codes of the grainlab tool.
enum ExitCode : int { exit_ok = 0, exit_failure = 1, exit_bad_input = 2 };

/// An error of a subcommand's step and the exit code the command ends with (exit_bad_input,
/// exit_failure); an empty message: already said on stderr. The steps of a command return
/// std::optional<Failure>, and the command prints it once with its own prefix.
struct Failure {
  int code;
  std::string message;
};

/// Registers a subcommand on `app`. The callback runs the command and returns its exit code.
using CommandRunner = std::function<int()>;
void register_command(CLI::App& app, CLI::App* sub, CommandRunner run);

/// The processes of the MPI run this grainlab is part of (campaign/mpi_farm.hpp), or null when
/// no MPI launcher started it. Only study and calibrate run over several processes; the other
/// commands refuse to.
study::JobFarm* job_farm();
void set_job_farm(study::JobFarm* farm);

/// Exit code chosen by whichever subcommand ran.
int& selected_exit_code();

/// Threads of a command that runs one simulation (demo, prepare, triaxial, bench) when none are
/// asked: one. Results do not depend on it (deterministic mode: bit-identical at any count), so
/// the default is the one that never oversubscribes a shared machine; a study runs one test per
/// core instead (study --jobs).
inline constexpr int default_threads = 1;

/// The most threads (or parallel jobs) a command accepts: 4 × this machine's cores. More would
/// only oversubscribe the cores, and a huge count makes the OpenMP runtime fail at start.
int max_threads();

/// A CLI11 check for --threads / --jobs: an integer in [min, max_threads()] (min 1 for threads,
/// 0 for jobs, where 0 means one per core).
CLI::Validator thread_count(int min);

/// A CLI11 check for a rate or an inertial number: a finite number > 0.
CLI::Validator positive_number();

// One declaration per subcommand file.
void add_analyze_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_demo_command(CLI::App& app);
void add_report_command(CLI::App& app);
void add_grading_command(CLI::App& app);
void add_shape_command(CLI::App& app);
void add_triaxial_command(CLI::App& app);
void add_study_command(CLI::App& app);
void add_prepare_command(CLI::App& app);
void add_calibrate_command(CLI::App& app);

}  // namespace grainlab::cli
