// grainlab study [FILE]: runs a declarative study (TOML; docs/triaxial.md), or with no file the
// built-in default, the paper's Table 2 at "quick" fidelity (--fidelity paper: the exact sizes).
#include <cstdio>
#include <filesystem>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "config/config.hpp"
#include "core/output_dir.hpp"
#include "study/interrupt.hpp"
#include "study/study.hpp"

namespace grainlab::cli {
namespace {

struct StudyArgs {
  std::string file;
  std::string fidelity = "quick";
  std::string builtin = "table2";
  std::string cache;
  std::string index_library;  // empty: the built-in library; "none": no library
  std::vector<std::string> sets;
  std::string out;
  bool resume = false, force = false, json = false, print_default = false;
  bool fidelity_given = false, builtin_given = false;
  int jobs = -1;
  int threads_per_rank = 1;
};

void print_progress(const study::Progress& p) { fmt::print(stderr, "{}\n", study::format_progress(p)); }

// --index-library: the built-in one unless given; "none" looks up none (every index record not in
// the cache is computed).
std::vector<std::filesystem::path> index_libraries(const StudyArgs& a) {
  if (a.index_library.empty()) return study::default_index_libraries();
  if (a.index_library == "none") return {};
  return {std::filesystem::path(a.index_library)};
}

// A worker process of an MPI study: reads the same study, then runs the tests rank 0 hands it.
// It exits 0 unless it crashes: mpirun ends the whole run when a process exits non-zero, and
// rank 0 reports every test's outcome (and why a rank ran none).
int serve_study_command(const StudyArgs& a, const study::StudyDef& def, const std::filesystem::path& dir) {
  study::JobFarm* farm = job_farm();
  const int rank = farm->rank();
  study::StudyOptions o;
  o.resume = a.resume;
  o.cache_dir = a.cache;
  o.index_libraries = index_libraries(a);
  o.stop = study::install_stop_handler();
  o.progress = [rank](const study::Progress& p) { fmt::print(stderr, "rank {}: {}\n", rank, study::format_progress(p)); };
  o.command_line = "grainlab study " + a.file;
  o.farm = farm;
  o.threads_per_test = a.threads_per_rank;
  if (auto r = study::serve_study(def, dir, o); !r) fmt::print(stderr, "grainlab study: {}\n", r.error().message);
  return exit_ok;
}

int run_study_command(const StudyArgs& a) {
  const study::Fidelity fid = a.fidelity == "paper" ? study::Fidelity::Paper : study::Fidelity::Quick;
  const study::Builtin which = a.builtin == "table2-e0" ? study::Builtin::Table2LiteralE0 : study::Builtin::Table2;
  if (!a.file.empty() && (a.fidelity_given || a.builtin_given)) {
    fmt::print(stderr, "grainlab study: --fidelity and --builtin choose a built-in study; they cannot be used with FILE "
                       "'{}' (set sizes and rates in the file, or --set KEY=VALUE)\n", a.file);
    return exit_bad_input;
  }
  if (a.print_default) {
    fmt::print("{}", study::default_study_toml(fid, which));
    return exit_ok;
  }
  auto cfg = a.file.empty() ? config::Config::parse(study::default_study_toml(fid, which),
                                                    fmt::format("<built-in study {}>", a.builtin))
                            : config::Config::load(a.file);
  if (!cfg) {
    fmt::print(stderr, "grainlab study: {}\n", cfg.error().message);
    return exit_bad_input;
  }
  if (auto r = cfg->apply_overrides(a.sets); !r) {
    fmt::print(stderr, "grainlab study: {}\n", r.error().message);
    return exit_bad_input;
  }
  auto def = study::parse_study(*cfg);
  // Every process of an MPI run reads the study; rank 0 alone says what is wrong with it.
  study::JobFarm* farm = job_farm();  // under mpirun, also -np 1: one test per process at a time
  const bool worker = farm && !farm->coordinator();
  if (!def) {
    if (!worker) fmt::print(stderr, "grainlab study: {}\n", def.error().message);
    return exit_bad_input;
  }
  if (farm && a.force) {
    // Each process would pick its own new folder.
    if (!worker) fmt::print(stderr, "grainlab study: --force cannot be used over MPI: name a new folder with -o DIR\n");
    return exit_bad_input;
  }
  if (!worker)
    for (const auto& n : def->notes) fmt::print(stderr, "grainlab study: note: {}\n", n);
  if (a.jobs >= 0) def->jobs = a.jobs;
  std::filesystem::path dir = a.out.empty() ? std::filesystem::path("grainlab-runs") / def->name : std::filesystem::path(a.out);
  if (worker) return serve_study_command(a, *def, dir);
  if (a.force && std::filesystem::exists(dir)) dir = unused_path(dir);  // recompute, in a new folder
  // A folder whose tests were asked with other inputs is bad input: its results do not answer
  // this study (the message lists what differs).
  if (auto r = study::check_run_folders(*def, dir); !r) {
    fmt::print(stderr, "grainlab study: {}\n", r.error().message);
    return exit_bad_input;
  }
  if (farm)
    fmt::print(stderr, "grainlab study: {} tests of '{}' in {} over {} MPI processes ({} thread(s) per test)\n",
               def->tests.size(), def->name, dir.string(), farm->size(), a.threads_per_rank);
  else
    fmt::print(stderr, "grainlab study: {} tests of '{}' in {}\n", def->tests.size(), def->name, dir.string());
  study::StudyOptions o;
  o.farm = farm;
  o.threads_per_test = a.threads_per_rank;
  o.resume = a.resume;
  o.cache_dir = a.cache;
  o.index_libraries = index_libraries(a);
  o.stop = study::install_stop_handler();
  o.progress = print_progress;
  o.command_line = "grainlab study " + a.file;
  auto r = study::run_study(*def, dir, o);
  if (!r) {
    fmt::print(stderr, "grainlab study: {}\n", r.error().message);
    return exit_failure;
  }
  if (r->interrupted) {
    fmt::print(stderr, "grainlab study: interrupted; checkpoints are in {}: continue with --resume -o {}\n",
               dir.string(), dir.string());
    return exit_failure;
  }
  if (a.json) fmt::print("{}\n", r->json.dump(2));
  else fmt::print("{}", r->table);
  fmt::print(stderr, "grainlab study: table in {}\n", (dir / "study_table.txt").string());
  // A state out of reach is a finding, reported, not a failed run; any other error fails it.
  bool failed = false;
  for (const auto& f : r->failed) {
    fmt::print(stderr, "grainlab study: test {} {}: {}\n", f.test, f.state_not_reached ? "not run" : "failed", f.message);
    failed = failed || !f.state_not_reached;
  }
  return failed ? exit_failure : exit_ok;
}

}  // namespace

void add_study_command(CLI::App& app) {
  auto a = std::make_shared<StudyArgs>();
  auto* sub = app.add_subcommand("study", "Run a study (TOML; default: the paper's Table 2 at quick fidelity)");
  sub->add_option("file", a->file, "Study file (TOML); none = the built-in default");
  auto* fid = sub->add_option("--fidelity", a->fidelity,
                               "Built-in study: quick (about 35 min on 2 cores) or paper (Table 2 sphere counts)")
                  ->check(CLI::IsMember({"quick", "paper"}));
  auto* bi = sub->add_option("--builtin", a->builtin,
                             "Built-in study: table2 (Table 2's gradings at D_r = 0.42 against their own index void "
                             "ratios; the default) or table2-e0 (Table 2's literal e0, the glass balls' lab values)")
                 ->check(CLI::IsMember({"table2", "table2-e0"}));
  sub->add_option("--cache", a->cache,
                  "Folder of cached index void ratios (default <study folder>/cache); share it between studies");
  sub->add_option("--index-library", a->index_library,
                  "Read-only folder of index records looked up after the cache (default: the source tree's "
                  "data/index-library, converged records of the built-in studies); none = compute every one not cached")
      ->check([](const std::string& v) {
        std::error_code ec;
        return v == "none" || std::filesystem::is_directory(v, ec)
                   ? std::string()
                   : fmt::format("expected a folder of index records or none, got '{}' (no such folder)", v);
      });
  sub->add_option("--set", a->sets, "Override a key: --set shear.strain_rate_per_s=2 (repeatable)");
  sub->add_option("-o,--output", a->out, "Study folder (default grainlab-runs/<name>)");
  sub->add_flag("--resume", a->resume, "Continue interrupted tests (finished ones are never recomputed)");
  sub->add_flag("--force", a->force, "Recompute everything in a new folder");
  sub->add_option("--jobs", a->jobs, "Tests run in parallel (0 = one per core; default: the file's [study] jobs)")->check(thread_count(0));
  sub->add_option("--threads-per-rank", a->threads_per_rank,
                  "Under mpirun: threads of each test (each process runs one test at a time; default 1)")
      ->check(thread_count(1));
  sub->add_flag("--print-default", a->print_default, "Print the built-in default study file and exit");
  sub->add_flag("--json", a->json, "Print the study results as one JSON document");
  register_command(app, sub, [a, fid, bi] {
    a->fidelity_given = fid->count() > 0;
    a->builtin_given = bi->count() > 0;
    return run_study_command(*a);
  });
}

}  // namespace grainlab::cli
