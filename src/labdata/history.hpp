#pragma once
// grainlab's own test outputs: history.csv (one row per output interval) and summary.json
// (specimen facts, numerical settings, provenance, results). Layouts: docs/analysis.md.
// Also the one entry point that reads any supported file (read_test).
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "labdata/gdslab.hpp"
#include "labdata/lab_csv.hpp"

namespace grainlab::labdata {

/// summary.json's schema. /2 (2026-12-21): one numerics record, each setting under the name of
/// its config key (time_step_s, damping, density_scale, particle_law.kn_N_per_m, …) where /1 had
/// some twice (dt_s and world.time_step_s, density_scaling and world.density_scale, …). Records
/// of /1 are still read (summary_schema_accepted).
inline constexpr const char* summary_schema = "grainlab.summary/2";
/// True for the schemas a reader accepts: grainlab.summary/1 and /2.
bool summary_schema_accepted(const nlohmann::json& schema);

/// The history.csv columns, in the order the runner writes them (docs/analysis.md).
const std::vector<std::string>& history_columns();
/// The columns the reader needs (the rest are optional).
const std::vector<std::string>& history_required_columns();

struct RunData {
  LabRead read;                                        ///< curve (SI) + warnings
  std::map<std::string, std::vector<double>> columns;  ///< every numeric column as written (file units)
  nlohmann::json summary;                              ///< summary.json; null when absent
  std::filesystem::path dir;                           ///< folder of the run
};

/// Reads history.csv text (file_name for messages).
Expected<RunData> parse_history(std::string_view text, const std::string& file_name);
/// Reads a run: a history.csv file, or a folder holding one; summary.json beside it is read when
/// present and gives the test's name, loading type, p'0, e0 and Cu.
Expected<RunData> read_run(const std::filesystem::path& path);

/// Fills curve facts (name, loading, p0, e0, Cu) from a summary.json; errors name the key.
Expected<void> apply_summary(const nlohmann::json& s, const std::string& file, analysis::TestCurve& c);

/// Options for reading any supported test file.
struct InputOptions {
  ColumnMap map;            ///< for lab CSV/TSV (used when the file is neither history nor GDSLAB)
  bool have_map = false;    ///< false: a plain CSV that is not a history.csv is an error
  GdsOptions gds;
};
/// Reads a run folder, a history.csv, a GDSLAB export or a mapped lab CSV/TSV, chosen by content.
Expected<RunData> read_test(const std::filesystem::path& path, const InputOptions& o);

}  // namespace grainlab::labdata
