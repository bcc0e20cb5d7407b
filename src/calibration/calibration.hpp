#pragma once
// Calibration of the DEM micro-parameters (μ, k_n, k_s) against one drained and one undrained
// lab test, as the study did (docs/calibration.md):
//
//   config (TOML)  →  CalibrationDef (lab curves read and checked, specimens, tests, parameter
//                      space, strain grid, weights, optimiser)   — no DEM run yet
//   DemObjective   →  per parameter vector: the drained and the undrained test (two threads),
//                      each in DIR/evals/<key>/<test>/ (study::run_test: history.csv, summary.json),
//                      resampled on the grid, misfit (calibration/misfit.hpp)
//   optimise()     →  NLopt in the unit cube, every value through the evaluation log
//   write_results  →  best.json, misfit_history.svg, fit_*.svg
//
// Specimens. In the default mode "fixed-fabric" each test's specimen is built (or loaded) ONCE,
// with the material's own laws, consolidated to p0', and saved as a text packing
// (DIR/specimens/<test>/packing.txt); every evaluation starts from that packing, sets the
// candidate laws (the time step follows the candidate k_n), re-consolidates to p0' and shears.
// All evaluations share one fabric, so the misfit varies with the parameters only. In mode
// "rebuild" every evaluation builds its specimen with the candidate laws (prep friction fixed):
// the fabric then changes with k_n and μ as well, as a lab would see with another material.
#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/curve.hpp"
#include "calibration/eval_log.hpp"
#include "calibration/misfit.hpp"
#include "calibration/optimiser.hpp"
#include "calibration/parameters.hpp"
#include "config/config.hpp"
#include "core/expected.hpp"
#include "dem/contact_law.hpp"
#include "schema/grading.hpp"
#include "schema/specimen.hpp"
#include "study/runner.hpp"

namespace grainlab::calibration {

/// The parameters a calibration may fit (or set in --evaluate).
/// The parameters a calibration can fit: the numeric keys of the material's sphere law, as the
/// contact-law registry names them (for "linear": kn_N_per_m, ks_N_per_m, mu, damping_normal,
/// damping_shear), so that a fitted value has the name it has in every config and summary.
std::vector<std::string> parameter_names(const dem::ContactLaw& law);
/// A parameter name of before the registry's keys ("k_n") → its name now ("kn_N_per_m"); empty
/// if it was not renamed.
std::string renamed_parameter(const std::string& old_name);

enum class SpecimenMode { FixedFabric, Rebuild };

struct LabInput {
  std::filesystem::path file;            ///< as resolved (relative to the config file)
  std::string origin;                    ///< where the file was named ("calib.toml:7")
  analysis::TestCurve curve;             ///< as read (SI)
  GridCurve grid;                        ///< on the strain grid
  std::vector<std::string> warnings;
  std::string format;                    ///< history / csv / gdslab
};

struct TestSetup {
  std::string name;                      ///< "drained" | "undrained"
  study::TestSpec spec;                  ///< specimen, consolidation, shear (laws: the material's)
  schema::SpecimenRecipe recipe;         ///< how a built specimen is made (the definition's record)
  LabInput lab;
};

struct CalibrationDef {
  std::string name = "calibration";
  SpecimenMode mode = SpecimenMode::FixedFabric;
  bool parallel = true;                  ///< drained and undrained tests on two threads
  dem::ContactLaw law;                   ///< the material's sphere law (values not fitted)
  schema::GradingDef grading;            ///< [grading]: of the built specimens
  double mu_wall = 0;                    ///< wall friction (wall k_n, k_s follow the sphere law's)
  ParameterSpace space;
  OptimiserDef optimiser;
  StrainGrid grid;
  MisfitWeights weights;
  std::optional<TestSetup> drained, undrained;
  std::string resolved_toml;

  /// What defines the DEM runs (mode, laws, specimens, numerics, consolidation, shear), as JSON.
  nlohmann::json dem_json() const;
  /// dem_json() plus what defines the misfit (lab curves, grid, weights).
  nlohmann::json objective_json() const;
  /// 16 hex digits of a hash of objective_json(): the evaluation log's fingerprint.
  std::string fingerprint() const;
  /// 16 hex digits of a hash of dem_json(): part of every evaluation folder's key, so a folder
  /// is only reused by runs with the same specimens and numerics.
  std::string dem_fingerprint() const;
};

/// Reads a calibration from a parsed config (overrides applied): reads and checks the lab
/// curves (files relative to `base_dir`), every bound and key; unknown keys are errors naming
/// FILE:LINE. Nothing runs.
Expected<CalibrationDef> parse_calibration(config::Config& cfg, const std::filesystem::path& base_dir);

/// "mu=0.45,kn_N_per_m=3e7" → {{"mu", 0.45}, {"kn_N_per_m", 3e7}}; names must be in
/// parameter_names(law).
Expected<std::map<std::string, double>> parse_assignments(std::string_view text, const dem::ContactLaw& law);

/// The sphere law with the named values set (the rest from `base`), through the registry;
/// checked, errors naming the key.
Expected<dem::ContactLaw> law_with(const dem::ContactLaw& base, const std::map<std::string, double>& values);

using Logger = std::function<void(const std::string&)>;

/// The DEM side of the objective: base specimens, evaluation folders, curves.
class DemObjective {
 public:
  /// Fixed-fabric mode: builds (or reuses, when present) the base specimens in dir/specimens.
  static Expected<DemObjective> create(const CalibrationDef& def, const std::filesystem::path& dir,
                                       Logger log = {}, const std::atomic<bool>* stop = nullptr);

  /// Runs the tests for these values (names ⊂ parameter_names(law); the rest from the material)
  /// into dir/evals/<key>/ (a finished folder is reused, an interrupted one continued) and
  /// returns the misfit with its terms.
  Expected<ObjectiveValue> evaluate(const std::map<std::string, double>& values);
  /// One test (k: index among the calibration's tests, drained first; test_count() of them)
  /// of the evaluation at these values, into its folder, as evaluate() runs it; evaluate()
  /// later finds it finished. A process of an MPI calibration runs these (docs/scaling.md).
  Expected<study::RunOutcome> run_test(const std::map<std::string, double>& values, std::size_t k) const;
  std::size_t test_count() const;
  /// The objective over the fitted parameters, for optimise().
  Objective objective();

  /// DEM curves of an evaluation folder (relative to dir), for the figures.
  struct Curves {
    std::optional<analysis::TestCurve> drained, undrained;
  };
  Expected<Curves> curves(const std::string& folder) const;

  /// True once an evaluation was stopped by the stop flag.
  bool interrupted() const { return interrupted_; }
  const std::filesystem::path& dir() const { return dir_; }
  /// Base specimen facts (fixed-fabric mode), by test name.
  const nlohmann::json& specimens() const { return specimens_; }

 private:
  Expected<std::filesystem::path> evaluation_dir(const std::map<std::string, double>& values,
                                                 const dem::ContactLaw& law) const;
  const CalibrationDef* def_ = nullptr;
  std::filesystem::path dir_;
  Logger log_;
  const std::atomic<bool>* stop_ = nullptr;
  std::map<std::string, std::filesystem::path> packing_;  // fixed fabric: test → packing file
  nlohmann::json specimens_ = nlohmann::json::object();
  bool interrupted_ = false;
};

/// Folder key of a parameter vector: 16 hex digits of a hash of the DEM fingerprint and the
/// names and exact values.
std::string evaluation_key(const std::string& dem_fingerprint, const std::map<std::string, double>& values);

/// Writes best.json, misfit_history.svg and the fitted-curve figures (fit_drained_q.svg,
/// fit_drained_eps_v.svg, fit_undrained_q.svg, fit_undrained_path.svg) into `out`.
struct ResultFiles {
  std::vector<std::string> files;
  Evaluation best;                       ///< the evaluation of least misfit
  nlohmann::json document;               ///< best.json, as written
};
Expected<ResultFiles> write_results(const CalibrationDef& def, const DemObjective& obj, const OptimiseResult& r,
                                    const EvaluationLog& log, const std::filesystem::path& out,
                                    const nlohmann::json& extra);

/// The figures alone (for tests): fitted curves of DEM (best, and start when given) over lab.
Expected<std::vector<std::string>> write_fit_figures(const CalibrationDef& def, const DemObjective::Curves& best,
                                                     const DemObjective::Curves* start,
                                                     const std::filesystem::path& out);
Expected<void> write_history_figure(const std::vector<Evaluation>& sequence, const std::filesystem::path& file);

}  // namespace grainlab::calibration
