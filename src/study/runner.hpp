#pragma once
// One triaxial test from specimen to results, in a run folder of its own:
//
//   <run>/request.json         what was asked: the test's resolved inputs (TestSpec::request),
//                              written first; a later run into the folder must ask the same
//   <run>/specimen.ckpt        the consolidated specimen (World checkpoint; reusable by other tests)
//   <run>/consolidation.csv    the consolidation trace (step, σ_x, σ_y, σ_z, unbalanced, e)
//   <run>/run.json             specimen facts, provenance, wall time (from the saved specimen on)
//   <run>/shear-a.ckpt + shear-a.state, shear-b.*, shear.checkpoint
//                              the latest shear checkpoint: a World and controller-state pair,
//                              written into the generation not in use; shear.checkpoint (one
//                              atomic rename) names the current one; removed when the test is done
//   <run>/history.csv          one row per output interval (docs/analysis.md); rewritten at every
//                              checkpoint, final when summary.json exists
//   <run>/summary.json         specimen facts, numerics, provenance, wall time, SPEC §8 results
//   <run>/snapshots/           ParaView files (eps_XXXX_spheres.vtp, ..., spheres.pvd, walls.pvd)
//
// A folder with summary.json holds a finished test and is never recomputed or overwritten. Any
// other folder of a test is an unfinished one, and resume = true continues it from what it holds:
// a shear checkpoint (bit-identically: the pair is saved between two steps and committed as one
// unit), else the saved specimen (run.json + specimen.ckpt: the shear starts from it), else
// nothing complete (killed during the preparation: the preparation starts again, deterministic).
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/expected.hpp"
#include "dem/world.hpp"
#include "grading/grading.hpp"
#include "packing/specimen.hpp"
#include "schema/outputs.hpp"
#include "schema/specimen.hpp"
#include "study/specimen_state.hpp"
#include "study/sweep.hpp"
#include "study/test_summary.hpp"
#include "triaxial/protocol.hpp"

namespace grainlab::study {

/// Where the specimen comes from.
enum class SpecimenSource {
  Build,       ///< built on the fly from a grading (see SpecimenSpec::method), then consolidated
  Checkpoint,  ///< a saved World (normally a consolidated specimen.ckpt): used as it is
  Packing,     ///< an imported "x y z r" text packing (packing/text_packing.hpp), re-consolidated
};

struct SpecimenSpec {
  SpecimenSource source = SpecimenSource::Build;
  std::filesystem::path path;          ///< checkpoint or packing file
  /// Packing: the largest overlap accepted, as a fraction of the smaller radius (packing::PackingChecks).
  double packing_max_overlap = 0.05;
  grading::FamilyDef grading;          ///< Build: the grading (d50, Cu, family)
  std::size_t spheres = 2429;          ///< Build: number of spheres
  std::uint64_t seed = 1;              ///< Build: placement and sampling seed
  double density = 2500.0;             ///< solid density [kg/m³] (Build, Packing)
  double initial_solid_fraction = 0.30;  ///< Build: random placement density
  /// Build: friction during radius growth (< 0: the law's μ). Lower friction packs denser, so
  /// this is the knob for e0 until the study's own preparation (issue 3) lands.
  double prep_friction = -1;
  /// Prepared, friction-adjusted: the largest preparation friction searched (< 0: the law's μ;
  /// packing::SpecimenDef::friction_max).
  double prep_friction_max = -1;
  /// Per-particle mass scaling (explicit option, recorded): spheres smaller than this diameter
  /// get the mass of a sphere of this diameter (density ρ·(d_ref/d)³), which raises the
  /// critical time step of wide gradings to that of d_ref. 0 = off.
  double mass_scaling_d_m = 0;
  /// Build: how the specimen is made. Prepared: packing::prepare_specimen to target_e0 at p0'
  /// with `prep_method` (docs/specimens.md: friction-adjusted by default, or the study's
  /// method). Growth: one radius growth to p0' with prep_friction, e0 is what it is.
  enum class Method { Prepared, Growth } method = Method::Growth;
  packing::PrepMethod prep_method = packing::PrepMethod::FrictionAdjusted;
  double target_e0 = -1;               ///< Prepared: e0 at p0' to reach; Growth: reported beside the realised one (< 0: none)
  /// The state asked for (e0, D_r or ψ; study/specimen_state.hpp). A D_r or ψ target becomes
  /// target_e0 once its references are known (resolve_target); they are kept in state_ref and
  /// reported with the realised e0, D_r and ψ.
  StateTarget state;
  std::optional<StateReference> state_ref;
  double e_tolerance = 0.003;          ///< Prepared: |e0 − target| accepted
  double box_length = 0;               ///< Prepared: cube side [m] (sizing a); 0 = from d50 and e0 (sizing b)
  /// Build: a tabulated grading (sieve file or points); when set it replaces `grading`.
  std::optional<grading::GradingCurve> curve;
  dem::WorldDef world;                 ///< laws, damping, density scale, threads (Build, Packing)
};

/// Where a test comes from (summary.json's "study" record; empty fields are not written): the
/// study file's table names, or the critical state line it is part of, or the calibration
/// evaluation that ran it.
struct TestOrigin {
  std::string study, fidelity, specimen, grading, material;  ///< a study's test
  std::string csl;                     ///< a drained test of this grading's critical state line
  std::string calibration;             ///< a calibration's evaluation ...
  std::map<std::string, double> params;  ///< ... at these parameter values
  std::vector<SweepValue> sweep;       ///< a [sweep] test's values (study/sweep.hpp)
  bool empty() const {
    return study.empty() && fidelity.empty() && specimen.empty() && grading.empty() && material.empty() &&
           csl.empty() && calibration.empty() && params.empty() && sweep.empty();
  }
};
nlohmann::json to_json(const TestOrigin& o);

/// A built specimen's recipe (schema/specimen.hpp) in the runner's terms: count, seed, state,
/// method, tolerance, box, frictions, placement, mass scaling, boundary.
void apply_recipe(const schema::SpecimenRecipe& r, SpecimenSpec& s);

struct TestSpec {
  std::string name = "test";
  int index = 0;                       ///< the study's test number
  SpecimenSpec specimen;
  triaxial::ConsolidationDef consolidation;
  triaxial::ShearDef shear;
  /// ε_a of the VTP snapshots, the contact network, seconds between shear checkpoints
  /// (schema/outputs.hpp, the [outputs] table).
  std::vector<double> snapshot_strains = schema::OutputsDef{}.snapshot_strains;
  bool contact_network = schema::OutputsDef{}.contact_network;
  double checkpoint_every_s = schema::OutputsDef{}.checkpoint_every_s;
  int threads = 1;                     ///< threads for this test's World (shear)
  std::string command_line;            ///< for provenance
  TestOrigin origin;                   ///< summary.json "study"
  /// What decides this test's results, as asked (request.json; study::test_request): compared
  /// with the folder's record before anything runs in it. Null: not recorded (the CSL's drained
  /// tests, whose cache folders are named by a hash of their inputs).
  nlohmann::json request;
};

struct Progress {
  std::string name, phase;             ///< phase: "specimen", "consolidation", "shear", "done"
  double eps_a = 0, q = 0, p = 0;      ///< current state [-], [Pa], [Pa]
  double eta_s = -1;                   ///< estimated seconds left in this phase (< 0: unknown)
  std::string note;                    ///< a log line instead of a state (e.g. a preparation step)
};
using ProgressFn = std::function<void(const Progress&)>;
/// One progress line for stderr: "[name] phase eps_a q p' ETA", or "[name] note".
std::string format_progress(const Progress& p);

struct RunOptions {
  bool resume = false;                 ///< continue an interrupted test in the folder
  const std::atomic<bool>* stop = nullptr;  ///< set (e.g. by SIGINT): checkpoint and return
  ProgressFn progress;
  double progress_every_s = 5;
  /// Tests only: stop (after a checkpoint, as if interrupted) once ε_a reaches this.
  double interrupt_at_strain = -1;
  /// Tests only (fault injection): end the process at once (std::_Exit(fault_exit_code), as a
  /// kill -9 would) when the run reaches this named point: "specimen.ckpt", "run.json",
  /// "shear-world", "shear-state", "shear-commit", "history" (docs/triaxial.md).
  std::string fault_at;
  /// Tests only: the number of the fault_at point's occurrence that ends the process (1 = first).
  int fault_occurrence = 1;
};
inline constexpr int fault_exit_code = 86;

struct RunOutcome {
  enum class Status { Finished, AlreadyDone, Interrupted } status = Status::Finished;
  std::filesystem::path dir;
  TestSummary summary;                 ///< the finished test (Finished / AlreadyDone)
  std::uint64_t final_state_hash = 0;  ///< World::state_hash at the end (or at the interruption)
  /// Neighbour rebuilds and spatial re-sorts of the World during this call's shear steps (tests:
  /// that a determinism check really crosses rebuilds and re-sorts).
  std::uint64_t shear_pair_rebuilds = 0, shear_resorts = 0;
};

/// The start of the error of a test whose specimen cannot be brought to the state asked for (the
/// preparation's limit note follows): a finding about the material and the box, not a fault of
/// the run. A study lists such a test as "state not reached" and still succeeds.
inline constexpr const char* state_not_reached_tag = "state not reached: ";

/// A consolidated specimen ready for shear, with its facts for summary.json.
struct Specimen {
  dem::World world;
  nlohmann::json facts;                ///< "specimen" object (+ "consolidation")
  /// The first consolidation's trace (consolidation.csv; the facts hold how it ended).
  std::vector<triaxial::ConsolidationPoint> consolidation_trace;
};

/// Prepared specimens: packing::prepare_specimen with the spec's grading, size, e0 and laws and
/// the consolidation's tolerances and servo.
Expected<packing::Specimen> prepare_to_e0(const SpecimenSpec& s, const triaxial::ConsolidationDef& c,
                                          const packing::Logger& log = {});

/// Builds/loads and consolidates a specimen (no files written).
Expected<Specimen> prepare_specimen(const SpecimenSpec& s, const triaxial::ConsolidationDef& c,
                                    const ProgressFn& progress = {}, const std::string& name = {});

/// consolidation.csv: step, σ_x, σ_y, σ_z [kPa], unbalanced ratio, e, one row per check.
std::string consolidation_csv(const std::vector<triaxial::ConsolidationPoint>& trace);

/// Specimen facts of a world (realised grading, N, box, e, Z).
nlohmann::json specimen_facts(const dem::World& w);

/// Runs (or resumes, or skips) one test in `dir`.
Expected<RunOutcome> run_test(const TestSpec& spec, const std::filesystem::path& dir, const RunOptions& o);

/// True when `dir` holds a finished test (summary.json) / an interrupted one (a shear
/// checkpoint, or a saved specimen not yet sheared, or an unfinished preparation).
bool is_finished(const std::filesystem::path& dir);
bool is_interrupted(const std::filesystem::path& dir);

/// The differences between a folder's request.json and a new request, one "key: was → now" line
/// each (dotted keys; at most `max_lines`, then a count); empty when they agree.
std::vector<std::string> request_differences(const nlohmann::json& had, const nlohmann::json& asked,
                                             std::size_t max_lines = 12);

/// Fails when `dir` holds a test (finished or not) whose request.json differs from
/// spec.request, naming the differing keys: its results would not answer this request.
Expected<void> check_folder_request(const TestSpec& spec, const std::filesystem::path& dir);

}  // namespace grainlab::study
