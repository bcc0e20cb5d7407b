#pragma once
// SPEC §8–9 results as JSON, CSV and a readable table. The JSON object of one test is the
// "results" member of a test's summary.json (docs/analysis.md, "summary.json"), so the triaxial
// runner calls results_json(curve) and stores what it returns. Stresses in kPa, strains as
// fractions; a value that does not exist is null and its "status" says why (never NaN).
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/fit.hpp"
#include "analysis/results.hpp"

namespace grainlab::analysis {

inline constexpr const char* results_schema = "grainlab.results/1";

nlohmann::json to_json(const TestResults& r);
nlohmann::json to_json(const ExpFit& f);
nlohmann::json to_json(const CriticalState& c);  ///< the "critical_state" object

/// Reads to_json(TestResults)'s object back (a finished test's summary.json "results"): every
/// value it holds, in SI units (kPa × 1e3, so a stress may differ from the one written by an
/// ulp). Not in the object, so left empty: the second-order-work series (d2W per increment;
/// `grainlab analyze` writes them) and the options the object does not list. The error names
/// `source` and the key.
Expected<TestResults> results_from_json(const nlohmann::json& j, std::string_view source);

/// The critical-state rule on the interior's q, p' [Pa] and e (the measurement-sphere columns of
/// history.csv), rows with a non-finite value left out: "critical_state_interior" of a test's
/// results (docs/triaxial.md §3). Status "no_measurement_sphere" when fewer than 2 rows remain.
nlohmann::json interior_critical_state_json(const std::vector<double>& eps_a, const std::vector<double>& eps_v,
                                            const std::vector<double>& q, const std::vector<double>& p,
                                            const std::vector<double>& e, const AnalysisOptions& o = {});

/// analyze() + to_json(): what a runner writes under "results" in summary.json.
Expected<nlohmann::json> results_json(const TestCurve& c, const AnalysisOptions& o = {});

/// One CSV header and one row per test (units in the column names; empty cell = not found,
/// with the reason in the *_status column).
std::string results_csv_header();
std::string results_csv_row(const TestResults& r);

/// The second-order-work series of one test as CSV (eps_a, d2w_kPa, d2w_norm, ...).
std::string d2w_csv(const TestResults& r);

/// A fixed-width table of the main results, one line per test, for a terminal.
std::string results_table(const std::vector<TestResults>& rs);

}  // namespace grainlab::analysis
