#pragma once
// grainlab report: figures in the layout of the study (q–ε_a, q–p', Δu–ε_a, d²W–ε_a, ε_v–ε_a,
// q_s and q_pt versus Cu with the fits, grading curves, e_max/e_min versus Cu, the state maps
// D_r and ψ versus Cu marked by kind of undrained response, the critical state line of each
// grading that has one) and one self-contained report.html (figures inlined, tables with the
// specimens' state, provenance of every test).
#include <filesystem>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/results.hpp"
#include "core/expected.hpp"
#include "labdata/history.hpp"

namespace grainlab::report {

struct ReportOptions {
  std::filesystem::path input;    ///< a run folder (history.csv + summary.json) or a study folder of runs
  std::filesystem::path out_dir;  ///< empty: <input>/report (or report-2, ... if it exists)
  analysis::AnalysisOptions analysis;
  bool png = false;               ///< also write <figure>.png beside each SVG (needs rsvg-convert, Debian librsvg2-bin)
};

struct Figure {
  std::string file;   ///< e.g. "q_eps.svg"
  std::string title;
  std::string svg;    ///< the SVG document
};

struct ReportSummary {
  std::filesystem::path dir;
  std::vector<std::string> runs;      ///< run folders read, in report order
  std::vector<std::string> figures;   ///< SVG files written
  std::vector<std::string> skipped;   ///< figures not drawn and why
  std::vector<std::string> warnings;
};

/// The group of a swept test in the figures and fits against Cu: its [sweep] values other than
/// Cu and the loading ("relative_density = 0.42, test.p0_kPa = 400"), from summary.json's
/// study.sweep record (an object); "" when there is none (one group, as before sweeps).
std::string sweep_group(const nlohmann::json& sweep);

/// Finds the runs under `input`: itself if it holds history.csv, else every folder below it
/// (up to 3 levels) that does, sorted by (summary test index, folder name).
Expected<std::vector<std::filesystem::path>> find_runs(const std::filesystem::path& input);

/// Reads and analyses the runs, writes the SVG figures and report.html. Never overwrites.
Expected<ReportSummary> write_report(const ReportOptions& o);

}  // namespace grainlab::report
