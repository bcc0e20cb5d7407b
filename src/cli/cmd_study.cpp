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
  std::vector<std::string> sets;
  std::string out;
  bool resume = false, force = false, json = false, print_default = false;
  int jobs = -1;
};

void print_progress(const study::Progress& p) { fmt::print(stderr, "{}\n", study::format_progress(p)); }

int run_study_command(const StudyArgs& a) {
  const study::Fidelity fid = a.fidelity == "paper" ? study::Fidelity::Paper : study::Fidelity::Quick;
  if (a.print_default) {
    fmt::print("{}", study::default_study_toml(fid));
    return exit_ok;
  }
  auto cfg = a.file.empty() ? config::Config::parse(study::default_study_toml(fid), "<built-in default study>")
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
  if (!def) {
    fmt::print(stderr, "grainlab study: {}\n", def.error().message);
    return exit_bad_input;
  }
  for (const auto& n : def->notes) fmt::print(stderr, "grainlab study: note: {}\n", n);
  if (a.jobs >= 0) def->jobs = a.jobs;
  std::filesystem::path dir = a.out.empty() ? std::filesystem::path("grainlab-runs") / def->name : std::filesystem::path(a.out);
  if (a.force && std::filesystem::exists(dir)) dir = unused_path(dir);  // recompute, in a new folder
  fmt::print(stderr, "grainlab study: {} tests of '{}' in {}\n", def->tests.size(), def->name, dir.string());
  study::StudyOptions o;
  o.resume = a.resume;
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
  return exit_ok;
}

}  // namespace

void add_study_command(CLI::App& app) {
  auto a = std::make_shared<StudyArgs>();
  auto* sub = app.add_subcommand("study", "Run a study (TOML; default: the paper's Table 2 at quick fidelity)");
  sub->add_option("file", a->file, "Study file (TOML); none = the built-in default");
  sub->add_option("--fidelity", a->fidelity, "Built-in default: quick (<= 15 min on 2 cores) or paper (Table 2 sizes)")
      ->check(CLI::IsMember({"quick", "paper"}));
  sub->add_option("--set", a->sets, "Override a key: --set shear.strain_rate_per_s=2 (repeatable)");
  sub->add_option("-o,--output", a->out, "Study folder (default grainlab-runs/<name>)");
  sub->add_flag("--resume", a->resume, "Continue interrupted tests (finished ones are never recomputed)");
  sub->add_flag("--force", a->force, "Recompute everything in a new folder");
  sub->add_option("--jobs", a->jobs, "Tests run in parallel (0 = one per core)");
  sub->add_flag("--print-default", a->print_default, "Print the built-in default study file and exit");
  sub->add_flag("--json", a->json, "Print the study results as one JSON document");
  register_command(app, sub, [a] { return run_study_command(*a); });
}

}  // namespace grainlab::cli
