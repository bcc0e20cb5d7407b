#include "labdata/analyze_run.hpp"

#include <fmt/core.h>

#include "analysis/results_json.hpp"

namespace grainlab::labdata {

Expected<AnalyzedRun> analyze_run(const RunData& run, const std::string& file, const analysis::AnalysisOptions& o) {
  auto r = analysis::analyze(run.read.curve, o);
  if (!r) return make_error("{}: {}", file, r.error().message);
  nlohmann::json tj = analysis::to_json(*r);
  // A grainlab run also has the interior's stresses (measurement sphere, docs/triaxial.md §3).
  const auto& col = run.columns;
  if (col.count("q_ms_kPa") && col.count("p_ms_kPa") && col.count("e_ms")) {
    std::vector<double> q = col.at("q_ms_kPa"), p = col.at("p_ms_kPa");
    for (double& v : q) v *= 1e3;
    for (double& v : p) v *= 1e3;
    tj["critical_state_interior"] =
        analysis::interior_critical_state_json(col.at("eps_a"), col.at("eps_v"), q, p, col.at("e_ms"), o);
  }
  tj["file"] = file;
  tj["format"] = run.read.format;
  return AnalyzedRun{std::move(*r), std::move(tj)};
}

}  // namespace grainlab::labdata
