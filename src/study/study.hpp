#pragma once
// A study: one declarative TOML file (materials, gradings, specimens, tests, outputs) → a set of
// triaxial tests run in parallel, each in its own folder, and the study table (the paper's
// Table 2 as run, with q_s, q_pt, the onset of d²W < 0 and the fits across Cu).
//
// File layout (every key optional unless marked; SI unless the key names a unit; the built-in
// default is default_study_toml(), printed by `grainlab study --print-default`):
//
//   [study]        name, jobs (0 = one per core), fidelity (a label)
//   [materials.M]  density_kg_per_m3, kn_N_per_m, ks_N_per_m, mu, mu_wall, damping,
//                  density_scale, time_step_safety
//   [gradings.G]   family ("log-linear" | "lognormal"), d50_mm, cu
//   [specimens.S]  grading (required), material (required), spheres, seed, prep_friction,
//                  initial_solid_fraction, e0 (the study's value, reported), mass_scaling_d_mm
//   [shear]        defaults for every test: p0_kPa, final_strain, strain_rate_per_s or
//                  inertial_number, output_interval, servo_relaxation, servo_max_wall_speed,
//                  servo_integral_steps
//   [consolidation] stress_tolerance, unbalanced_tolerance, relaxation, max_wall_speed,
//                  integral_steps, max_steps
//   [outputs]      snapshots (list of ε_a), contact_network, checkpoint_every_s
//   [tests.T]      specimen (required), loading ("CIDC" | "CIUC", required), index, and any
//                  [shear] key to override it for this test
//
// Unknown keys are errors naming file, line and key (config::Config::check_unknown).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/config.hpp"
#include "study/run_test.hpp"

namespace grainlab::study {

enum class Fidelity { Quick, Paper };

/// The built-in default study: the paper's Table 2 (SPEC §11) at the given fidelity.
std::string default_study_toml(Fidelity f);

struct StudyDef {
  std::string name = "study";
  int jobs = 0;                 ///< parallel tests; 0 = hardware threads
  std::vector<TestSpec> tests;  ///< in index order
  std::string resolved_toml;    ///< the configuration as used
  /// "FILE:LINE: [gradings.x] is used by no test; skipped": tables no test refers to. They are
  /// not errors (a study cut to some of its tests keeps its library of gradings and
  /// materials), but they are not read either, so the runner prints them.
  std::vector<std::string> notes;
};

/// Reads a study from a parsed config (overrides already applied); checks unknown keys.
Expected<StudyDef> parse_study(config::Config& cfg);

/// Reads the [consolidation] keys (stress_tolerance, unbalanced_tolerance, relaxation,
/// max_wall_speed, integral_steps, max_steps) over `defaults`; shared by every config that
/// consolidates specimens (study, calibration).
Expected<triaxial::ConsolidationDef> read_consolidation_keys(config::Config& c, triaxial::ConsolidationDef defaults);

struct StudyOptions {
  bool resume = false;
  const std::atomic<bool>* stop = nullptr;
  ProgressFn progress;
  std::string command_line;
};

struct StudyOutcome {
  std::vector<RunOutcome> runs;
  std::string table;            ///< the printed study table
  nlohmann::json json;          ///< study.json
  bool interrupted = false;
  double wall_time_s = 0;
};

/// Runs every test of the study under `dir` (one sub-folder per test), then writes
/// study_table.txt, study.json, results.csv and config.resolved.toml into `dir`.
Expected<StudyOutcome> run_study(const StudyDef& def, const std::filesystem::path& dir, const StudyOptions& o);

}  // namespace grainlab::study
