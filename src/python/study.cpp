// Studies and tests: grainlab.Study (a study file or a dict with its keys, or a built-in study),
// Study.run (study::run_study: the same folders, provenance and resume rules as `grainlab
// study`), and each test's results (TestResult: summary.json as a dict, history.csv as NumPy
// columns).
#include <cstdio>
#include <map>

#include <fmt/core.h>

#include "core/output_dir.hpp"
#include "labdata/history.hpp"
#include "python/common.hpp"
#include "study/study.hpp"

namespace grainlab::python {
namespace {

namespace fs = std::filesystem;

/// history.csv as {column name: 1-D float64 array}, in the file's column order (the names carry
/// the units: sigma1_kPa, eps_a, ...). The library's reader (labdata::parse_history) parses it.
py::dict history_dict(const fs::path& path) {
  fs::path file = fs::is_directory(path) ? path / "history.csv" : path;
  auto run = take(labdata::read_run(file));
  py::dict d;
  for (const auto& name : labdata::history_columns())
    if (auto it = run.columns.find(name); it != run.columns.end()) d[py::str(name)] = array_of(it->second);
  for (const auto& [name, values] : run.columns)
    if (!d.contains(py::str(name))) d[py::str(name)] = array_of(values);
  return d;
}

struct TestResult {
  std::string name, status, error;
  fs::path dir;
  nlohmann::json summary;  ///< summary.json (null when the test did not finish)
};

struct StudyRun {
  fs::path dir;
  std::string table, results_csv;
  nlohmann::json json;
  double wall_time_s = 0;
  std::vector<TestResult> tests;
};

struct Study {
  study::StudyDef def;
  std::string source;  ///< the file, "dict" or the built-in study's name (provenance)
};

Study make_study(const py::object& source, const std::vector<std::string>& overrides) {
  fs::path file;
  config::Config cfg = config_from(source, overrides, "dict", &file);
  Study s{take(study::parse_study(cfg)), file.empty() ? std::string("dict") : file.string()};
  return s;
}

Study builtin_study(const std::string& fidelity, const std::string& which, const std::vector<std::string>& overrides) {
  if (fidelity != "quick" && fidelity != "paper")
    throw Error(fmt::format("fidelity: expected 'quick' or 'paper', got '{}'", fidelity));
  if (which != "table2" && which != "table2-e0")
    throw Error(fmt::format("builtin: expected 'table2' or 'table2-e0', got '{}'", which));
  const auto fid = fidelity == "paper" ? study::Fidelity::Paper : study::Fidelity::Quick;
  const auto b = which == "table2-e0" ? study::Builtin::Table2LiteralE0 : study::Builtin::Table2;
  // The same source name as the CLI's built-in study, so messages read the same.
  auto cfg = take(config::Config::parse(study::default_study_toml(fid, b), fmt::format("<built-in study {}>", which)));
  take(cfg.apply_overrides(overrides));
  return Study{take(study::parse_study(cfg)), fmt::format("<built-in study {} {}>", which, fidelity)};
}

StudyRun run(const Study& s, const py::object& output_dir, std::optional<int> jobs, bool resume, bool force,
             const py::object& cache, const py::object& progress) {
  study::StudyDef def = s.def;
  if (jobs) {
    def.jobs = checked_threads("jobs", *jobs, 0);  // 0 = one per core
  }
  fs::path dir = output_dir.is_none() ? fs::path("grainlab-runs") / def.name : as_path(output_dir);
  if (force && fs::exists(dir)) dir = unused_path(dir);  // recompute, in a new folder (as --force)
  // A folder whose tests were asked with other inputs is refused before anything runs (the
  // message lists what differs), as `grainlab study` does.
  take(study::check_run_folders(def, dir));
  study::StudyOptions o;
  o.resume = resume;
  if (!cache.is_none()) o.cache_dir = as_path(cache);
  auto sink = progress_sink(progress);
  if (sink) o.progress = [sink](const study::Progress& p) { sink(study::format_progress(p)); };
  o.command_line = fmt::format("python: grainlab.Study({}).run(output_dir={}{})", s.source, dir.string(),
                               resume ? ", resume=True" : "");
  auto out = run_interruptible([&](const std::atomic<bool>* stop) {
    study::StudyOptions oo = o;
    oo.stop = stop;
    auto r = study::run_study(def, dir, oo);
    if (r && r->interrupted)
      std::fprintf(stderr, "grainlab: interrupted; checkpoints are in %s: continue with run(..., resume=True)\n",
                   dir.string().c_str());
    return r;
  });
  auto r = take(std::move(out));
  if (r.interrupted) {  // stopped without a signal seen here (not expected): still an interruption
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  StudyRun sr;
  sr.dir = dir;
  sr.table = r.table;
  sr.results_csv = r.results_csv;
  sr.json = r.json;
  sr.wall_time_s = r.wall_time_s;
  std::map<std::string, const study::StudyOutcome::Failure*> failed;
  for (const auto& f : r.failed) failed[f.test] = &f;
  for (std::size_t k = 0; k < def.tests.size(); ++k) {
    TestResult t;
    t.name = def.tests[k].name;
    t.dir = dir / t.name;
    if (auto it = failed.find(t.name); it != failed.end()) {
      t.status = it->second->state_not_reached ? "state_not_reached" : "failed";
      t.error = it->second->message;
    } else if (k < r.runs.size()) {
      const auto& run = r.runs[k];
      t.status = run.status == study::RunOutcome::Status::AlreadyDone ? "already_done"
                 : run.status == study::RunOutcome::Status::Interrupted ? "interrupted"
                                                                         : "finished";
      t.summary = run.summary.document;
    }
    sr.tests.push_back(std::move(t));
  }
  return sr;
}

}  // namespace

void bind_study(py::module_& m) {
  py::class_<TestResult>(m, "TestResult",
                         "One test of a study run: its folder and results (the files `grainlab study` writes).")
      .def_readonly("name", &TestResult::name, "The test's name ([tests.NAME]).")
      .def_readonly("status", &TestResult::status,
                    "'finished' (run now), 'already_done' (found finished in the folder, not recomputed), "
                    "'interrupted', 'failed' or 'state_not_reached' (see error).")
      .def_readonly("error", &TestResult::error, "Why the test failed (empty otherwise).")
      .def_readonly("dir", &TestResult::dir, "The test's folder (request.json, history.csv, summary.json, ...).")
      .def_property_readonly(
          "summary", [](const TestResult& t) { return to_python(t.summary); },
          "summary.json as a dict (None when the test did not finish): specimen facts, numerics, provenance, "
          "results (SPEC §8), units as the keys say (q_kPa, box_mm, ...).")
      .def_property_readonly(
          "history", [](const TestResult& t) { return history_dict(t.dir); },
          "history.csv as {column: 1-D float64 array} (a fresh copy read from the file at each access), with the "
          "CSV's names and units: eps_a [-], eps_v [-], q_kPa, p_kPa, sigma1_kPa ... e [-], ...")
      .def("__repr__", [](const TestResult& t) { return fmt::format("<grainlab.TestResult {} {}>", t.name, t.status); });

  py::class_<StudyRun>(m, "StudyRun", "What Study.run returns: the study folder, its table and each test's results.")
      .def_readonly("dir", &StudyRun::dir, "The study folder.")
      .def_readonly("table", &StudyRun::table, "The study table as `grainlab study` prints it (study_table.txt).")
      .def_readonly("results_csv", &StudyRun::results_csv, "results.csv's text: SPEC §8 results, one row per test.")
      .def_readonly("wall_time_s", &StudyRun::wall_time_s, "Wall time of the run [s].")
      .def_property_readonly(
          "json", [](const StudyRun& r) { return to_python(r.json); }, "study.json as a dict.")
      .def_readonly("tests", &StudyRun::tests, "One TestResult per test, in index order.")
      .def("test", [](const StudyRun& r, const std::string& name) {
        for (const auto& t : r.tests)
          if (t.name == name) return t;
        throw py::key_error(name);
      }, py::arg("name"), "The TestResult of the test named `name` (KeyError if none).");

  py::class_<Study>(m, "Study", R"(A study: materials, gradings, specimens and triaxial tests (docs/triaxial.md).

Study(source, overrides=[]): source is a study file (TOML; str or os.PathLike) or a dict with
the same keys (nested dicts are tables: {"tests": {"t1": {"loading": "CIUC", ...}}}). Overrides
are "key=value" strings as the CLI's --set. Bad input raises grainlab.Error with the CLI's message
(FILE:LINE: key: what is expected; for a dict, dict['tests']['t1']['loading'] in place of FILE:LINE).)")
      .def(py::init(&make_study), py::arg("source"), py::arg("overrides") = std::vector<std::string>{})
      .def_static("builtin", &builtin_study, py::arg("fidelity") = "quick", py::arg("builtin") = "table2",
                  py::arg("overrides") = std::vector<std::string>{},
                  "The built-in study of `grainlab study` (Table 2; fidelity 'quick' or 'paper'; builtin 'table2' "
                  "or 'table2-e0'), with overrides.")
      .def_property_readonly("name", [](const Study& s) { return s.def.name; })
      .def_property_readonly("jobs", [](const Study& s) { return s.def.jobs; },
                             "Tests run in parallel ([study] jobs; 0 = one per core).")
      .def_property_readonly("tests", [](const Study& s) {
        std::vector<std::string> n;
        for (const auto& t : s.def.tests) n.push_back(t.name);
        return n;
      }, "The tests' names, in index order.")
      .def_property_readonly("notes", [](const Study& s) { return s.def.notes; },
                             "Notes of the reader (tables no test uses), as the CLI prints them.")
      .def_property_readonly("resolved_toml", [](const Study& s) { return s.def.resolved_toml; },
                             "The configuration as used (config.resolved.toml).")
      .def("run", &run, py::arg("output_dir") = py::none(), py::arg("jobs") = py::none(), py::arg("resume") = false,
           py::arg("force") = false, py::arg("cache") = py::none(), py::arg("progress") = true,
           R"(Runs the study into output_dir (default grainlab-runs/<name>), as `grainlab study` does:
one folder per test (request.json, specimen.ckpt, history.csv, summary.json, ...), then
study_table.txt, study.json, results.csv and config.resolved.toml. Finished tests are never
recomputed or overwritten; a folder whose tests were asked with other inputs is refused
(grainlab.Error naming the keys); resume=True continues interrupted tests from their checkpoints;
force=True runs in a new folder (name-2, ...) when output_dir exists.

jobs: tests in parallel (default the file's [study] jobs; 0 = one per core); each test's World
runs on 1 thread, or on every core when jobs == 1 (the study runner's rule). The GIL is released
while it runs. Ctrl-C stops every test at its next check, leaves its checkpoint (as the CLI does)
and raises KeyboardInterrupt; run again with resume=True. progress: True prints the CLI's
progress lines on stderr, a callable gets each line, False prints nothing. cache: the folder of
cached index void ratios and critical state lines (default <output_dir>/cache).)");

  m.def("read_history", &history_dict, py::arg("path"),
        "A history.csv (or a run folder holding one) as {column: 1-D float64 array}, the CSV's names and units.");
  m.def("read_summary", [](const py::object& path) {
    fs::path p = as_path(path);
    if (fs::is_directory(p)) p /= "summary.json";
    return to_python(take(study::read_summary(p)).document);
  }, py::arg("path"), "A summary.json (or a run folder holding one) as a dict, checked by the library's reader.");
  m.def("default_study_toml", [](const std::string& fidelity, const std::string& which) {
    return study::default_study_toml(fidelity == "paper" ? study::Fidelity::Paper : study::Fidelity::Quick,
                                     which == "table2-e0" ? study::Builtin::Table2LiteralE0 : study::Builtin::Table2);
  }, py::arg("fidelity") = "quick", py::arg("builtin") = "table2",
        "The built-in study file (`grainlab study --print-default`).");
}

}  // namespace grainlab::python
