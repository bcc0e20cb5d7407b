#include "study/distributed.hpp"

#include <fstream>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

namespace grainlab::study {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A test as its process runs it (the thread count changes no result: deterministic mode).
TestSpec job_spec(const TestSpec& test, const StudyOptions& o) {
  TestSpec spec = test;
  spec.command_line = o.command_line;
  spec.threads = std::max(1, o.threads_per_test);
  return spec;
}

}  // namespace

std::string test_job(const TestSpec& test, const fs::path& dir, const StudyOptions& o) {
  const TestSpec spec = job_spec(test, o);
  RunOptions ro;
  ro.resume = o.resume;
  ro.stop = o.stop;
  ro.progress = o.progress;
  auto r = run_test(spec, dir / spec.name, ro);
  if (!r) return json{{"status", "failed"}, {"error", r.error().message}}.dump();
  return json{{"status", r->status == RunOutcome::Status::Interrupted ? "interrupted" : "finished"}}.dump();
}

namespace {

// The record of an earlier MPI run is kept (campaign.earlier-N.json), never overwritten.
void keep_earlier_record(const fs::path& record) {
  if (!fs::exists(record)) return;
  fs::path keep;
  for (int n = 1; fs::exists(keep = record.parent_path() / fmt::format("campaign.earlier-{}.json", n)); ++n) {}
  std::error_code ec;
  fs::rename(record, keep, ec);
}

}  // namespace

std::vector<std::optional<Error>> run_tests_on_farm(const StudyDef& def, const std::vector<std::size_t>& order,
                                                    const fs::path& dir, const StudyOptions& o,
                                                    std::vector<RunOutcome>& runs) {
  std::vector<std::optional<Error>> errors(def.tests.size());
  std::vector<std::string> labels;
  for (const TestSpec& t : def.tests) labels.push_back(t.name);
  const fs::path record = dir / "campaign.json";
  keep_earlier_record(record);
  const auto reports = o.farm->run(
      order, labels, [&](std::size_t k) { return test_job(def.tests[k], dir, o); }, o.stop, record);
  for (std::size_t k = 0; k < def.tests.size(); ++k) {
    if (!reports[k]) continue;  // not started (stopped): its RunOutcome stays empty, the study is interrupted
    const JobFarm::Report& rep = *reports[k];
    json j;
    try {
      j = json::parse(rep.text);
    } catch (const std::exception& e) {
      errors[k] = Error{fmt::format("rank {} sent an unreadable report '{}': {}", rep.rank, rep.text, e.what())};
      continue;
    }
    const std::string status = j.value("status", "");
    const fs::path tdir = dir / def.tests[k].name;
    if (status == "failed") {
      errors[k] = Error{j.value("error", std::string("failed"))};
    } else if (status == "interrupted") {
      runs[k].status = RunOutcome::Status::Interrupted;
      runs[k].dir = tdir;
    } else if (!is_finished(tdir)) {
      // Without a shared file system the test's folder is on the other machine: say so rather
      // than run the test again here.
      errors[k] = Error{fmt::format("test {} finished on rank {} ({}), but '{}' holds no summary.json on this host "
                                    "({}): an MPI study needs its output folder on a file system every rank shares",
                                    def.tests[k].name, rep.rank, rep.host, tdir.string(),
                                    o.farm->hosts().front())};
    } else {
      // The finished test's outcome, as its folder holds it (run_test only reads a finished folder).
      RunOptions ro;
      ro.stop = o.stop;
      auto r = run_test(job_spec(def.tests[k], o), tdir, ro);
      if (r) runs[k] = *r;
      else errors[k] = r.error();
    }
  }
  return errors;
}

std::vector<std::string> tests_left_running(const StudyDef& def, const fs::path& dir) {
  std::vector<std::string> lines;
  std::ifstream in(dir / "campaign.json");
  if (!in) return lines;
  json rec;
  try {
    rec = json::parse(in);
  } catch (const std::exception&) {
    return lines;  // a record is written atomically; an unreadable one says nothing
  }
  const json& jobs = rec.value("jobs", json::object());
  for (const TestSpec& t : def.tests) {
    const auto j = jobs.find(t.name);
    if (j == jobs.end() || j->value("state", "") != "running" || is_finished(dir / t.name)) continue;
    lines.push_back(fmt::format("test {} was running on rank {} ({}, pid {}) when the MPI run started {} stopped; it "
                                "continues from its last checkpoint",
                                t.name, j->value("rank", -1), j->value("host", "?"), j->value("pid", -1L),
                                rec.value("started_utc", "?")));
  }
  return lines;
}

}  // namespace grainlab::study
