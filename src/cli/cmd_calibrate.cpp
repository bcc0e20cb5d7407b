// grainlab calibrate CONFIG [--set key=value]... [-o DIR] [--json] [--resume]
// grainlab calibrate CONFIG --evaluate mu=0.45,kn_N_per_m=3e7,ks_N_per_m=1e7 [--json] [-o DIR]
//
// Fits μ, k_n, k_s (or any numeric key of the sphere law) (docs/calibration.md) to one drained and one undrained lab test: bounded
// derivative-free NLopt optimiser, every evaluation appended to DIR/evaluations.jsonl and
// replayed by --resume, results in DIR (best.json, misfit_history.svg, fit_*.svg). With
// --evaluate the objective alone: the misfit and its terms for the given values, for external
// calibration tools (the DEM runs are kept under DIR/evals/<key>/ and reused by later calls).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include <fmt/core.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "calibration/calibration.hpp"
#include "cli/command.hpp"
#include "config/config.hpp"
#include "core/output_dir.hpp"
#include "io/provenance.hpp"
#include "study/interrupt.hpp"

namespace grainlab::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct CalibrateArgs {
  std::string config;
  std::vector<std::string> sets;
  std::string out;
  std::string evaluate;
  bool json = false, resume = false;
  std::string command_line;
};

void log_line(const std::string& s) { fmt::print(stderr, "grainlab calibrate: {}\n", s); }

std::string describe(const std::vector<std::string>& names, const std::vector<double>& x) {
  std::string s;
  for (std::size_t k = 0; k < names.size(); ++k) s += fmt::format("{}{} = {:.6g}", k ? ", " : "", names[k], x[k]);
  return s;
}

std::string terms_text(const std::map<std::string, double>& t) {
  std::string s;
  for (const auto& [k, v] : t) s += fmt::format("{}{} {:.4g}", s.empty() ? "" : ", ", k, v);
  return s;
}


// The calibration file with --set applied, parsed and checked, and the --evaluate values.
std::optional<Failure> load_definition(const CalibrateArgs& a, std::optional<calibration::CalibrationDef>& def_out,
                                       std::optional<std::map<std::string, double>>& eval_values) {
  auto cfg = config::Config::load(a.config);
  if (!cfg) return Failure{exit_bad_input, cfg.error().message};
  if (auto r = cfg->apply_overrides(a.sets); !r) return Failure{exit_bad_input, r.error().message};
  const fs::path base = fs::path(a.config).parent_path();
  auto def = calibration::parse_calibration(*cfg, base.empty() ? fs::path(".") : base);
  if (!def) return Failure{exit_bad_input, def.error().message};
  for (const auto* t : {&def->drained, &def->undrained})
    if (*t)
      for (const auto& w : (*t)->lab.warnings) log_line(fmt::format("{} lab curve: {}", (*t)->name, w));
  if (!a.evaluate.empty()) {
    auto v = calibration::parse_assignments(a.evaluate, def->law);
    if (!v) return Failure{exit_bad_input, fmt::format("--evaluate: {}", v.error().message)};
    if (auto l = calibration::law_with(def->law, *v); !l)
      return Failure{exit_bad_input, fmt::format("--evaluate {}: {}", a.evaluate, l.error().message)};
    eval_values = *v;
  }
  def_out = std::move(*def);
  return std::nullopt;
}

// --evaluate: the objective alone at the given values (its runs in dir/evals/<key>/).
std::optional<Failure> evaluate_once(const CalibrateArgs& a, const calibration::CalibrationDef& d,
                                     const std::map<std::string, double>& values, const fs::path& dir,
                                     const std::atomic<bool>* stop) {
  const calibration::CalibrationDef* def = &d;
  const std::map<std::string, double>* eval_values = &values;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Failure{exit_failure, fmt::format("cannot create '{}': {}", dir.string(), ec.message())};
  auto obj = calibration::DemObjective::create(*def, dir, log_line, stop);
  if (!obj) return Failure{exit_failure, obj.error().message};
  const auto t0 = std::chrono::steady_clock::now();
  auto v = obj->evaluate(*eval_values);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!v) return Failure{exit_failure, v.error().message};
  json params = json::object();
  for (const auto& [k, x] : *eval_values) params[k] = x;
  json out = {{"params", params}, {"misfit", v->total}, {"terms", v->terms},
              {"folder", (dir / v->folder).string()}, {"wall_time_s", wall},
              {"objective_fingerprint", def->fingerprint()}};
  if (a.json) fmt::print("{}\n", out.dump(2));
  else fmt::print("misfit J = {:.6g} ({}); runs in {}\n", v->total, terms_text(v->terms), (dir / v->folder).string());
  return std::nullopt;
}

// An evaluation's test as a farm job's report: {"status": "finished" | "interrupted" | "failed"}.
std::string test_report(const Expected<study::RunOutcome>& r) {
  if (!r) return json{{"status", "failed"}, {"error", r.error().message}}.dump();
  return json{{"status", r->status == study::RunOutcome::Status::Interrupted ? "interrupted" : "finished"}}.dump();
}

// The initial design's points by parameter name. Every process computes the same list from the
// same definition, so a job's index names its point (points already logged are in it too: their
// runs are finished folders, which a job only reads).
std::vector<std::map<std::string, double>> design_points(const calibration::CalibrationDef& def) {
  std::vector<std::map<std::string, double>> out;
  const auto names = def.space.names();
  for (const auto& x : calibration::initial_design(def.space, def.optimiser)) {
    std::map<std::string, double> v;
    for (std::size_t k = 0; k < names.size(); ++k) v[names[k]] = x[k];
    out.push_back(v);
  }
  return out;
}

// An MPI calibration's initial design (docs/scaling.md): each (point, test) pair is one job,
// run by whichever process is free; the optimiser then runs here as it does without MPI, finds
// those runs finished and logs the points in the same order.
std::optional<Failure> initial_design_on_farm(const calibration::CalibrationDef& def,
                                              const calibration::DemObjective& obj, const fs::path& dir,
                                              const std::atomic<bool>* stop) {
  study::JobFarm& farm = *job_farm();
  const auto points = design_points(def);
  const std::size_t tests = obj.test_count();
  std::vector<std::string> labels;
  for (const auto& v : points)
    for (std::size_t k = 0; k < tests; ++k) {
      std::string name;
      for (const auto& [p, x] : v) name += fmt::format("{}{}={:.6g}", name.empty() ? "" : ",", p, x);
      labels.push_back(fmt::format("{} test {}", name, k));
    }
  std::vector<std::size_t> order(labels.size());
  for (std::size_t j = 0; j < order.size(); ++j) order[j] = j;
  log_line(fmt::format("initial design: {} point(s) x {} test(s) over {} MPI processes", points.size(), tests, farm.size()));
  const auto reports = farm.run(
      order, labels, [&](std::size_t j) { return test_report(obj.run_test(points[j / tests], j % tests)); }, stop,
      dir / "campaign.json");
  for (std::size_t j = 0; j < reports.size(); ++j) {
    if (!reports[j]) continue;  // not started: stopped
    const json r = json::parse(reports[j]->text, nullptr, false);
    if (r.is_object() && r.value("status", "") == "failed")
      return Failure{exit_failure, fmt::format("initial design point {} (rank {}): {}", labels[j], reports[j]->rank,
                                               r.value("error", std::string()))};
  }
  return std::nullopt;
}

// A worker process of an MPI calibration: the same definition, the base specimens rank 0
// built (reused, never rebuilt), then the initial design's runs it is handed. Exits 0 unless
// it crashes (mpirun ends the whole run when a process exits non-zero); rank 0 reports.
int serve_calibration(const calibration::CalibrationDef& def, const fs::path& dir, const std::atomic<bool>* stop) {
  study::JobFarm& farm = *job_farm();
  const int rank = farm.rank();
  auto rank_log = [rank](const std::string& s) { fmt::print(stderr, "rank {}: grainlab calibrate: {}\n", rank, s); };
  if (!farm.wait_for_start()) return exit_ok;
  // Rank 0 opened the evaluation log before it built the specimens: a worker that does not see
  // it (or sees another calibration's) is on another file system.
  std::ifstream in(dir / "evaluations.jsonl");
  std::string header;
  std::getline(in, header);
  const json h = json::parse(header, nullptr, false);
  if (!in || !h.is_object() || h.value("objective", "") != def.fingerprint()) {
    farm.decline(fmt::format("it cannot read this calibration's '{}' on {}: the calibration folder must be on a file "
                             "system every rank shares", (dir / "evaluations.jsonl").string(),
                             farm.hosts()[static_cast<std::size_t>(rank)]));
    return exit_ok;
  }
  auto obj = calibration::DemObjective::create(def, dir, rank_log, stop);
  if (!obj) {
    farm.decline(obj.error().message);
    return exit_ok;
  }
  const auto points = design_points(def);
  const std::size_t tests = obj->test_count();
  farm.serve([&](std::size_t j) { return test_report(obj->run_test(points[j / tests], j % tests)); });
  return exit_ok;
}

// The calibration: a new one into DIR, or --resume from its evaluations.jsonl; results never
// overwrite a first run's (DIR/continued, ...).
std::optional<Failure> calibrate(const CalibrateArgs& a, const calibration::CalibrationDef& d, const fs::path& dir,
                                 const std::atomic<bool>* stop) {
  const calibration::CalibrationDef* def = &d;
  const fs::path log_path = dir / "evaluations.jsonl";
  const bool have_log = fs::exists(log_path);
  if (have_log && !a.resume) {
    return Failure{exit_bad_input, fmt::format("'{}' holds a calibration (evaluations.jsonl): pass --resume to "
                                               "continue it, or choose another -o DIR", dir.string())};
  }
  // Results of a first run go into DIR; a resumed run that finds them there writes its own
  // results into DIR/continued, DIR/continued-2, ... (never overwritten).
  const fs::path result_dir = fs::exists(dir / "best.json") ? unused_path(dir / "continued") : dir;
  if (auto prepared = prepare_output_dir(result_dir, {"best.json"}); !prepared)
    return Failure{exit_bad_input, prepared.error().message};
  // The resolved configuration and provenance of this invocation; a resumed run that finds the
  // first run's files adds its own beside them (config.resolved.resume-2.toml, ...).
  const json prov = io::provenance_json(a.command_line);
  auto first_free = [&](const std::string& stem, const std::string& ext) {
    fs::path p = result_dir / (stem + ext);
    for (int k = 2; fs::exists(p); ++k) p = result_dir / fmt::format("{}.resume-{}{}", stem, k, ext);
    return p;
  };
  for (const auto& [file, text] : {std::pair{first_free("config.resolved", ".toml"), def->resolved_toml},
                                   std::pair{first_free("provenance", ".json"), prov.dump(2)}})
    if (auto r = write_text_file_atomic(file, text); !r) return Failure{exit_failure, r.error().message};
  auto log = calibration::EvaluationLog::open(log_path, def->space.names(), def->fingerprint());
  if (!log) return Failure{exit_bad_input, log.error().message};
  for (const auto& w : log->warnings()) log_line(w);
  if (have_log) log_line(fmt::format("resuming: {} evaluations in {}", log->entries().size(), log_path.string()));
  const auto t0 = std::chrono::steady_clock::now();
  auto obj = calibration::DemObjective::create(*def, dir, log_line, stop);
  if (!obj) return Failure{exit_failure, obj.error().message};
  if (job_farm() && job_farm()->size() > 1) {
    if (auto f = initial_design_on_farm(*def, *obj, dir, stop)) return f;
  }
  const auto names = def->space.names();
  const bool two = def->parallel && def->drained && def->undrained && std::thread::hardware_concurrency() >= 2;
  log_line(fmt::format("{} parameter(s) [{}], {} (max {} evaluations), tests {}", names.size(),
                       fmt::join(names, ", "), calibration::algorithm_name(def->optimiser.algorithm),
                       def->optimiser.max_evaluations, two ? "in parallel (2 threads)" : "one after the other"));
  std::size_t n_seen = 0;
  auto r = calibration::optimise(def->space, def->optimiser, *log, obj->objective(),
                                 [&](const calibration::Evaluation& e, const calibration::Evaluation& best) {
                                   ++n_seen;
                                   log_line(fmt::format("eval {:3d}: {}  J = {:.5g} ({})  [{}]  best J = {:.5g}", n_seen,
                                                        describe(names, e.x), e.total, terms_text(e.terms),
                                                        e.replayed ? "from the log" : fmt::format("{:.1f} s", e.wall_time_s),
                                                        best.total));
                                 });
  if (!r) {
    if (obj->interrupted()) {
      log_line(fmt::format("interrupted; the evaluations so far are in {}: continue with --resume -o {}",
                           log_path.string(), dir.string()));
      return Failure{exit_failure, {}};  // said above
    }
    return Failure{exit_failure, r.error().message};
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json extra = {{"wall_time_s_this_run", wall},
                {"tests_in_parallel", two},
                {"evaluation_log", log_path.string()},
                {"provenance", prov}};
  auto res = calibration::write_results(*def, *obj, *r, *log, result_dir, extra);
  if (!res) return Failure{exit_failure, res.error().message};
  log_line(fmt::format("best: {}  J = {:.6g}  after {} evaluations ({} computed, {} replayed; {}); results in {}",
                       describe(names, r->best_x), r->best_total, r->evaluations, r->computed, r->replayed,
                       r->stop_reason, result_dir.string()));
  if (a.json) fmt::print("{}\n", res->document.dump(2));
  else fmt::print("best {}: J = {:.6g} ({})\n", describe(names, r->best_x), r->best_total, terms_text(res->best.terms));
  return std::nullopt;
}

int run_calibrate(const CalibrateArgs& a) {
  auto fail = [](const Failure& f) {
    if (!f.message.empty()) fmt::print(stderr, "grainlab calibrate: {}\n", f.message);
    return f.code;
  };
  std::optional<calibration::CalibrationDef> def;
  std::optional<std::map<std::string, double>> eval_values;
  if (auto f = load_definition(a, def, eval_values)) {
    if (job_farm() && !job_farm()->coordinator()) return f->code;  // rank 0 says what is wrong
    return fail(*f);
  }
  const fs::path dir = a.out.empty() ? fs::path("grainlab-runs") / ("calibrate-" + def->name) : fs::path(a.out);
  const std::atomic<bool>* stop = study::install_stop_handler();
  if (const study::JobFarm* farm = job_farm(); farm && farm->size() > 1) {
    if (eval_values) {
      if (farm->coordinator())
        fmt::print(stderr, "grainlab calibrate: --evaluate runs one evaluation: run it without mpirun\n");
      return exit_bad_input;
    }
    if (!farm->coordinator()) return serve_calibration(*def, dir, stop);
  }
  if (eval_values) {
    if (auto f = evaluate_once(a, *def, *eval_values, dir, stop)) return fail(*f);
    return exit_ok;
  }
  if (auto f = calibrate(a, *def, dir, stop)) return fail(*f);
  return exit_ok;
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  auto a = std::make_shared<CalibrateArgs>();
  auto* sub = app.add_subcommand("calibrate", "Fit the sphere law (mu, kn_N_per_m, ks_N_per_m, ...) to a drained and an undrained lab test (docs/calibration.md)");
  sub->add_option("config", a->config, "Calibration file (TOML)")->required();
  sub->add_option("--set", a->sets, "Override a key: --set optimiser.max_evaluations=20 (repeatable)");
  sub->add_option("-o,--output", a->out, "Calibration folder (default grainlab-runs/calibrate-<name>)");
  sub->add_flag("--resume", a->resume, "Continue a stopped calibration: logged evaluations are replayed, not recomputed");
  sub->add_option("--evaluate", a->evaluate,
                  "Only evaluate the objective for these values (mu=0.45,kn_N_per_m=3e7,ks_N_per_m=1e7) and print the misfit");
  sub->add_flag("--json", a->json, "Print the result as one JSON document");
  register_command(app, sub, [a] {
    a->command_line = "grainlab calibrate " + a->config;
    for (const auto& s : a->sets) a->command_line += " --set " + s;
    if (!a->evaluate.empty()) a->command_line += " --evaluate " + a->evaluate;
    if (a->resume) a->command_line += " --resume";
    if (!a->out.empty()) a->command_line += " -o " + a->out;
    return run_calibrate(*a);
  });
}

}  // namespace grainlab::cli
