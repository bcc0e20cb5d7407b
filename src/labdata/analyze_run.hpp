#pragma once
// One read test analysed as `grainlab analyze` reports it (the CLI and the Python module both
// call it): SPEC §8 results (analysis::analyze, analysis::to_json) and, for a grainlab run, the
// critical state of the interior (the measurement-sphere columns of history.csv).
#include <string>

#include <nlohmann/json.hpp>

#include "analysis/results.hpp"
#include "core/expected.hpp"
#include "labdata/history.hpp"

namespace grainlab::labdata {

struct AnalyzedRun {
  analysis::TestResults results;
  nlohmann::json json;             ///< one entry of results.json's "tests": to_json + interior, file, format
};

/// Analyses `run` (its curve as read, Cu/e0 already set by the caller); `file` names the input
/// in the record and in the error ("FILE: what failed").
Expected<AnalyzedRun> analyze_run(const RunData& run, const std::string& file, const analysis::AnalysisOptions& o);

}  // namespace grainlab::labdata
