#pragma once
// A test's results as the program passes them on: typed records, not JSON text.
//
//   SpecimenRecord  the consolidated specimen (run.json "specimen", summary.json "specimen"):
//                   what the warnings, the study table and the reports need, typed, beside the
//                   whole object as it is written.
//   TestSummary     a finished test (summary.json): the test, the specimen, the checks, the
//                   warnings and the SPEC §8 results (analysis::TestResults), and its history.
//
// The runner fills both from the values it computed; a folder that already holds a finished
// test, or a run.json written by an earlier process, is read back by the readers here, the only
// places that look a test's values up by key. summary.json and run.json are written from the
// `document` members (the object as a file holds it; study.json embeds it as it is).
#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/results.hpp"
#include "core/expected.hpp"
#include "study/specimen_state.hpp"
#include "triaxial/protocol.hpp"

namespace grainlab::study {

/// How a consolidation (the servo to p0') ended, as the specimen record keeps it.
struct ConsolidationEnd {
  bool converged = true;
  std::string ended;                  ///< "equilibrium", "settled" or "step cap"
  double unbalanced_max = 0;          ///< max unbalanced ratio at the end
};

/// The rest check at constant volume before the shear (docs/specimens.md §7).
struct RestCheckRecord {
  double relaxation = 0;              ///< p' lost / p'0
  double inertial_times = 0;          ///< the hold's length
  double sliding_fraction_end = 0;    ///< of the contacts, at the end of the hold
};

/// The size rule's verdict on the specimen (packing::check_size).
struct SizeRecord {
  bool representative = true;
  std::string rule;
  double box_over_d_max = 0, box_over_d50 = 0;
};

/// The state asked for and realised (summary.json specimen.state).
struct StateRecord {
  StateTarget target;
  double d_r = analysis::nan;         ///< realised D_r (NaN: no index void ratios)
  double psi = analysis::nan;         ///< realised ψ (NaN: no critical state line)
};

struct SpecimenRecord {
  std::size_t n_spheres = 0;
  std::array<double, 3> box_mm{};     ///< box or cell lengths [mm], as written
  double e0 = analysis::nan;          ///< void ratio at p0'
  double z0 = analysis::nan;          ///< coordination number at p0'
  double cu = analysis::nan;          ///< realised Cu
  double target_e0 = -1;              ///< the e0 asked for (< 0: none)
  std::string source;                 ///< "prepared", "built" (radius growth), "checkpoint", "packing"
  std::optional<StateRecord> state;
  ConsolidationEnd consolidation;
  std::optional<ConsolidationEnd> reconsolidation;  ///< after the optional relaxation
  std::optional<RestCheckRecord> rest_check;
  std::optional<SizeRecord> size;     ///< absent in records written before the size rule
  nlohmann::json document;            ///< the "specimen" object as written
};

/// Reads run.json's / summary.json's "specimen" object; the error names `source` and the key.
Expected<SpecimenRecord> specimen_record_from_json(const nlohmann::json& j, std::string_view source);

/// The shear's own checks (SPEC §7).
struct ShearChecks {
  double max_abs_eps_v = 0, max_sigma3_error = 0, mean_sigma3_error = 0, max_love_weber_p_deviation = 0;
};

struct TestSummary {
  std::string name;
  triaxial::Drainage loading = triaxial::Drainage::Undrained;
  double p0 = 0;                      ///< [Pa]
  double strain_rate = 0;             ///< [1/s]
  double max_inertial_number = 0;
  SpecimenRecord specimen;
  ShearChecks checks;
  std::vector<std::string> warnings;
  /// The SPEC §8 results; absent when the analysis failed (results_error says why). Read back
  /// from a file, the second-order-work series are empty (analysis::results_from_json).
  std::optional<analysis::TestResults> results;
  std::string results_error;
  double wall_time_s = 0;
  nlohmann::json document;            ///< summary.json as written
};

/// Reads a summary.json object (schema grainlab.summary/1); the error names `source` and the key.
Expected<TestSummary> summary_from_json(const nlohmann::json& j, std::string_view source);
/// Reads a finished test's summary.json file.
Expected<TestSummary> read_summary(const std::filesystem::path& file);

}  // namespace grainlab::study
