#pragma once
// A study's tests over the processes of a JobFarm (an MPI run; study/job_farm.hpp): the
// coordinator's and the workers' side of run_tests. Internal to the study module.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "study/study.hpp"

namespace grainlab::study {

/// One test as a farm job: runs it into dir/<name> (or finds it finished) and reports how it
/// ended: {"status": "finished" | "interrupted" | "failed", "error": ...}.
std::string test_job(const TestSpec& test, const std::filesystem::path& dir, const StudyOptions& o);

/// Coordinator: runs the tests of `order` over the farm (o.farm), records where each ran in
/// dir/campaign.json (an earlier run's record is kept as campaign.earlier-N.json), and fills
/// `runs` with each finished test's outcome, read from its folder. Returns each test's error.
std::vector<std::optional<Error>> run_tests_on_farm(const StudyDef& def, const std::vector<std::size_t>& order,
                                                    const std::filesystem::path& dir, const StudyOptions& o,
                                                    std::vector<RunOutcome>& runs);

/// The tests an earlier MPI run of this folder left running (dir/campaign.json) that are still
/// not finished, as lines for the log: "test b was running on rank 1 (host, pid 123) when the
/// MPI run started 2026-12-21T18:00:00Z stopped; it continues from its last checkpoint".
std::vector<std::string> tests_left_running(const StudyDef& def, const std::filesystem::path& dir);

}  // namespace grainlab::study
