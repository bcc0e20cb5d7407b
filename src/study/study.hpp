#pragma once
// A study: one declarative TOML file (materials, gradings, specimens, tests, outputs) → a set of
// triaxial tests run in parallel, each in its own folder, and the study table (the paper's
// Table 2 as run, with q_s, q_pt, the onset of d²W < 0 and the fits across Cu).
//
// File layout (every key optional unless marked; SI unless the key names a unit; the built-in
// default is default_study_toml(), printed by `grainlab study --print-default`):
//
//   [study]        name, jobs (0 = one per core), fidelity (a label)
//   [materials.M]  density_kg_per_m3, law, kn_N_per_m, ks_N_per_m, mu, mu_wall, damping,
//                  density_scale, time_step_safety, and the law's other keys (one reader:
//                  schema/material.hpp, shared with prepare and calibration configs)
//   [gradings.G]   family ("log-linear" | "lognormal"), d50_mm, cu (lognormal: dmin_mm, dmax_mm),
//                  or file (a sieve CSV), or d_mm + passing_percent (schema/grading.hpp)
//   [specimens.S]  grading (required), material (required), spheres, seed, method, box_mm,
//                  one of e0 | relative_density | state_parameter (the state it is prepared to;
//                  study/specimen_state.hpp), prep_friction, initial_solid_fraction,
//                  mass_scaling_d_mm, e_tolerance
//   [csl]          compute, p0_kPa (list), relative_density | e0, final_strain, strain_rate_per_s,
//                  output_interval: drained tests per grading and the fitted critical state line
//                  (study/csl_runs.hpp), for ψ
//   [index]        compute, spheres, stress_kPa, compaction_stress_kPa, mu_high, seed,
//                  max_steps, mass_scaling_d_mm (0: true masses, whatever the specimen's), ...:
//                  the index void ratios of every built specimen's grading (cached)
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
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/config.hpp"
#include "study/csl_runs.hpp"
#include "study/job_farm.hpp"
#include "study/runner.hpp"

namespace grainlab::study {

enum class Fidelity { Quick, Paper };
/// The built-in studies: Table 2's gradings at D_r = 0.42 against their own index void ratios
/// (the study's intent, its §3.4; the default), or at Table 2's literal e0, which are the glass
/// balls' lab values and give strongly dilative sphere fabrics (docs/triaxial.md §6).
enum class Builtin { Table2, Table2LiteralE0 };

/// A built-in study (SPEC §11) at the given fidelity.
std::string default_study_toml(Fidelity f, Builtin b = Builtin::Table2);

struct StudyDef {
  std::string name = "study";
  int jobs = 0;                 ///< parallel tests; 0 = hardware threads
  IndexSettings index;          ///< [index]: how index void ratios are measured
  CslSettings csl;              ///< [csl]: the critical state line of every grading (for ψ)
  std::vector<TestSpec> tests;  ///< in index order
  std::vector<std::string> sweep_keys;  ///< the [sweep] keys, in order (none: no sweep)
  std::string resolved_toml;    ///< the configuration as used
  /// "FILE:LINE: [gradings.x] is used by no test; skipped": tables no test refers to. They are
  /// not errors (a study cut to some of its tests keeps its library of gradings and
  /// materials), but they are not read either, so the runner prints them.
  std::vector<std::string> notes;
};

/// Reads a study from a parsed config (overrides already applied); checks unknown keys.
Expected<StudyDef> parse_study(config::Config& cfg);

/// Reads the [index] keys (compute, spheres, stress_kPa, compaction_stress_kPa, mu_high,
/// settle_inertial_times, settle_e_change, growth_inertial_number, seed): how index void ratios
/// are measured (study/specimen_state.hpp).
Expected<IndexSettings> read_index_keys(config::Config& c);

/// Reads the [csl] keys (the table's presence turns it on; compute = false turns it off).
Expected<CslSettings> read_csl_keys(config::Config& c);

struct StudyOptions {
  bool resume = false;
  /// Where index void ratios (and critical state lines) are cached; empty = <study dir>/cache.
  std::filesystem::path cache_dir;
  /// Read-only index records looked up after the cache (study/specimen_state.hpp); empty: none.
  std::vector<std::filesystem::path> index_libraries = default_index_libraries();
  const std::atomic<bool>* stop = nullptr;
  ProgressFn progress;
  std::string command_line;
  /// The processes of an MPI run (study/job_farm.hpp; null: this process alone). On
  /// the coordinator run_study hands the tests out over them, one per process at a time; the
  /// workers call serve_study.
  JobFarm* farm = nullptr;
  /// Threads of each test under a farm (one test per process at a time).
  int threads_per_test = 1;
};

struct StudyOutcome {
  std::vector<RunOutcome> runs;
  std::string table;            ///< the printed study table
  nlohmann::json json;          ///< study.json
  std::string results_csv;      ///< results.csv: the SPEC §8 results, one row per finished test
  bool interrupted = false;
  double wall_time_s = 0;
  std::map<std::string, CslRecord> csl;  ///< the critical state lines used (grading → record)
  struct Failure {
    std::string test, message;
    bool state_not_reached = false;  ///< the specimen's state is out of the preparation's reach
  };
  std::vector<Failure> failed;  ///< tests that stopped with an error (the others' results stand)
};

/// Each built test's state references (index void ratios, from `cache_dir` or computed with
/// by up to `jobs` threads in all) and its resolved e0 target (study/specimen_state.hpp); run_study calls it
/// first, grainlab triaxial for its one test.
/// `csls` (grading name → its critical state line) gives each test of that grading its ψ and resolves
/// state_parameter targets.
Expected<std::vector<TestSpec>> resolve_specimen_states(const StudyDef& def, const std::filesystem::path& cache_dir,
                                                        int jobs, const StudyOptions& o,
                                                        const std::map<std::string, CriticalStateLine>& csls = {});

/// Runs every test of the study under `dir` (one sub-folder per test), then writes
/// study_table.txt, study.json, results.csv and config.resolved.toml into `dir`.
Expected<StudyOutcome> run_study(const StudyDef& def, const std::filesystem::path& dir, const StudyOptions& o);

/// A worker process of an MPI study (o.farm, rank > 0): waits for the coordinator's run_study
/// to plan (index void ratios and critical state lines, which it leaves in the cache), reads the
/// same references from the cache, then runs the tests it is handed into `dir`, which must be
/// the coordinator's folder on a shared file system (checked: the worker declines otherwise).
Expected<void> serve_study(const StudyDef& def, const std::filesystem::path& dir, const StudyOptions& o);

/// Fails when a test folder under `dir` holds a test asked with other inputs than the study's
/// (run_test's request.json; all differences, test by test). run_study checks it first; the CLI
/// checks it before anything runs, as bad input (exit code 2).
Expected<void> check_run_folders(const StudyDef& def, const std::filesystem::path& dir);

}  // namespace grainlab::study
