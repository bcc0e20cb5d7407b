#pragma once
// Specimen preparation (SPEC §6, docs/specimens.md): from a grading, a sphere count and a target
// void ratio e0 to a sample in equilibrium at an isotropic stress p0' in the wall box.
//
// Methods (PrepMethod):
//   Study            the study's method: random placement at a low density (seeded); radius
//                    expansion by one common factor (a constant relative rate per step) to a
//                    pre-servo void ratio e_pre with the walls fixed; cycling with fixed walls
//                    until the unbalanced ratio (max/mean, Measures::unbalanced_max_ratio) is
//                    below its tolerance; then the wall servo to p0' (stress tolerance and
//                    unbalanced tolerance). e_pre is chosen by a bracketed secant iteration so
//                    that e0 at p0' hits the target; every iteration restarts from a checkpoint
//                    of the expanding cloud taken before the loosest e_pre tried.
//   FrictionAdjusted the preparation friction μ_prep ∈ [0, μ_test] is searched on sqrt(μ_prep)
//                    (e0 is nearly linear in it; a guess, secant steps, then Illinois once
//                    bracketed) so that e0 hits the target: expansion to a loose state,
//                    μ := μ_prep, growth to p0' (grow_to_stress), servo to p0' (looser
//                    equilibrium) — both arrested where e passes e0 + arrest_offset — then
//                    μ := μ_test and servo again to p0' with the full tolerances (the test
//                    friction is restored before shearing).
//
// Sizing (Sizing): (a) Box: cube side L, N and e0 given; the spheres drawn from the grading are
// scaled by one factor so that V_s = L³/(1 + e0) (the realised d50 is reported). (b) Grading:
// the grading's own sizes; the box follows, L = (V_s (1 + e0))^(1/3).
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/expected.hpp"
#include "dem/world.hpp"
#include "grading/grading.hpp"
#include "control/growth.hpp"
#include "control/rest.hpp"
#include "packing/servo_compaction.hpp"

namespace grainlab::packing {

enum class PrepMethod { Study, FrictionAdjusted };
Expected<PrepMethod> parse_prep_method(std::string_view name);  ///< "study" | "friction"
std::string_view prep_method_name(PrepMethod m);

enum class Sizing { Box, Grading };

/// Progress messages (one line each, no newline), e.g. for stderr.
using Logger = std::function<void(const std::string&)>;

struct SpecimenDef {
  grading::GradingCurve grading;       ///< target grading (sizes [m])
  std::size_t spheres = 2429;
  double e0 = 0.66;                    ///< target void ratio at p0' [-]
  Sizing sizing = Sizing::Box;
  double box_length = 12e-3;           ///< (a) cube side [m]
  double density = 2500.0;             ///< solid density [kg/m³]
  /// Mass scaling (explicit option, recorded): spheres whose final diameter is below this get
  /// the mass of a sphere of this diameter, which raises the critical time step of wide
  /// gradings to that of d_ref. 0 = off.
  double mass_scaling_d_m = 0;
  double p0 = 400e3;                   ///< isotropic consolidation stress [Pa]
  std::uint64_t seed = 1;              ///< drawing of the sizes and the placement
  PrepMethod method = PrepMethod::Study;
  dem::WorldDef world;                 ///< contact laws (μ of particle_law = test friction), damping, threads

  double e_tolerance = 0.003;          ///< |e0 − target| accepted [-]
  int max_iterations = 12;             ///< preparations tried per specimen
  double placement_solid_fraction = 0.30;  ///< solid fraction of the random cloud
  double expansion_rate = 5e-5;        ///< relative radius growth per step during expansion [-]
  double relax_unbalanced = 1e-3;      ///< fixed-wall cycling ends below this max/mean ratio
  std::uint64_t relax_max_steps = 200'000;
  std::uint64_t check_every = 100;     ///< steps between equilibrium checks
  CompactionDef compaction;            ///< servo to p0' (target_stress is set from p0)
  /// FrictionAdjusted: the void ratio of the loose state the growth starts from (relative to
  /// e0: e0 + this).
  double friction_loose_offset = 0.35;
  control::GrowthDef growth;                    ///< FrictionAdjusted: stress-driven growth (target set from p0)
  /// FrictionAdjusted: the servo phase with μ_prep ends when the stress is within tolerance and
  /// the unbalanced ratio is below this (or after prep_max_steps); the equilibrium that counts
  /// is the one with μ_test restored (CompactionDef tolerances). Frictionless and nearly
  /// frictionless packings creep for a very long time under a constant stress.
  double prep_unbalanced = 1e-2;
  std::uint64_t prep_max_steps = 400'000;
  /// FrictionAdjusted: a trial's compaction with μ_prep is arrested as soon as its void ratio
  /// reaches e0 + arrest_offset (then μ_test is restored as after an equilibrium; the offset
  /// leaves room for the small compaction that follows). Low-friction packings compact for a
  /// long time before they settle (docs/specimens.md §3): a trial that passes the target is
  /// stopped there instead of creeping on to a denser equilibrium. The μ_prep = 0 trial (the
  /// densest end of the search) may run creep_max_steps instead of prep_max_steps.
  double arrest_offset = 0.00075;
  std::uint64_t creep_max_steps = 2'000'000;
  /// FrictionAdjusted: the first μ_prep tried, and the slope de0/d sqrt(μ_prep) assumed for the
  /// first secant step (measured on Cu = 1.1, 2429 spheres: ≈ 0.22; docs/specimens.md).
  double friction_first_guess = 0.05;
  double friction_prior_slope = 0.22;
  /// FrictionAdjusted: the largest μ_prep searched (< 0: μ_test). Above μ_test the compaction
  /// with μ_prep is looser than the test friction makes it, and μ_test restored then compacts it
  /// only a little: the way to the looser states a low D_r asks for (the index e_max itself is
  /// made with μ = 1).
  double friction_max = -1;
  /// Study: first guess of e_pre − e0 (the elastic rebound from e_pre to e0 is small).
  double first_pre_offset = 0.0;
};

/// The void ratio in the measurement sphere of SpecimenFacts::e_measurement_sphere: centred in the
/// box, radius half the smallest side minus the largest sphere diameter. A box narrower than
/// 2 d_max (and a periodic cell, which has no wall layer) has none: radius 0 and void ratio NaN,
/// written as null in JSON and "no measurement sphere" in logs, never a number.
struct MeasurementSphere {
  double radius = 0;                                           ///< [m]
  double void_ratio = std::numeric_limits<double>::quiet_NaN();  ///< [-]
  bool exists() const { return radius > 0; }
};
MeasurementSphere measurement_sphere(const dem::World& w);

/// One preparation tried during the iteration.
struct PrepIteration {
  double parameter = 0;   ///< e_pre (Study) or μ_prep (FrictionAdjusted)
  double e0 = 0;          ///< void ratio reached at p0'
  std::uint64_t steps = 0;
  bool converged = false; ///< the servo met its tolerances
  double relax_unbalanced = 0;  ///< Study: max/mean ratio when the fixed-wall cycling ended
  std::uint64_t relax_steps = 0;
  bool arrested = false;  ///< FrictionAdjusted: the μ_prep compaction was stopped at the target void ratio
  bool settled = false;   ///< the servo to p0' ended by its settle rule (CompactionDef), not converged
  double creep_rate = 0;  ///< volumetric creep rate at the end of the servo [1/s] (CompactionReport)
  std::uint64_t creep_steps = 0;  ///< the span it was measured over
  /// FrictionAdjusted: the void ratio when μ_test was restored (the end of the μ_prep phase); e0
  /// below it is what the packing compacted with the test friction. NaN: the study method.
  double e_restored = std::numeric_limits<double>::quiet_NaN();
};

/// Everything reported about a specimen (SPEC §2, §5, §6).
struct SpecimenFacts {
  std::string method;
  std::string boundary = "walls";  ///< "walls" or "periodic" (dem::Boundary)
  std::uint64_t seed = 0;
  std::size_t spheres = 0;
  double e0_target = 0, e0 = 0;
  bool e0_within_tolerance = false;
  double e_tolerance = 0;
  std::string limit_note;          ///< when the target cannot be reached: why and by how much
  /// Void ratio in a measurement sphere at the box centre, one d_max clear of the nearest wall
  /// (dem::porosity_in_sphere): the interior without the looser wall layers. Reported beside e0
  /// (which is the box void ratio of SPEC §5) for comparison with codes that measure inside.
  double e_measurement_sphere = std::numeric_limits<double>::quiet_NaN();  ///< NaN: no measurement sphere
  double measurement_sphere_radius = 0;  ///< [m]
  double size_scale = 1;           ///< factor applied to the drawn sizes (sizing a)
  grading::Characteristics realised;  ///< realised grading of the spheres [m]
  double target_d50 = 0, target_cu = 0;  ///< of the target curve (after the size scale)
  double max_passing_error = 0;
  Vec3 box_lengths;                ///< [m] (periodic: the cell's widths)
  Vec3 wall_stress;                ///< [Pa] per axis, compression positive: the boundary's (walls or cell, dem::boundary_stress)
  Vec3 love_weber_diagonal;        ///< [Pa]
  double p = 0;                    ///< mean wall stress [Pa]
  double coordination = 0, coordination_no_rattlers = 0;
  std::size_t rattlers = 0;
  double sliding_fraction = 0;  ///< share of contacts at the Coulomb limit (dem::Measures), ≈ 0 at rest
  double unbalanced_max_ratio = 0, unbalanced_mean_ratio = 0;
  /// Volumetric creep rate at the end of the final servo [1/s], compression positive: ≈ 0 at
  /// rest; wide gradings creep at p0' although the stress is on target (docs/specimens.md).
  double creep_rate = 0;
  std::uint64_t creep_steps = 0;  ///< the span of creep_rate (< 100 t_i: a short servo phase)
  double mu_test = 0, mu_prep = 0;
  double e_pre = 0;                ///< Study: pre-servo void ratio of the accepted preparation
  std::vector<PrepIteration> iterations;
  std::uint64_t steps = 0;         ///< all steps of all iterations
  double wall_seconds = 0;
  double time_step = 0;
  double mass_scaling_d = 0;       ///< [m], 0 = no mass scaling
  int threads = 1;
};

struct Specimen {
  dem::World world;
  SpecimenFacts facts;
};

/// Builds the specimen; fails on bad input or a numerical failure. A target that the method
/// cannot reach is not an error: the closest preparation is returned with limit_note set.
Expected<Specimen> prepare_specimen(const SpecimenDef& def, const Logger& log = {});

/// Where a target inside the range of e0 reached was missed: the largest inversion of the trials
/// (a larger parameter — e_pre or μ_prep, both loosen — gave a denser e0 by more than
/// `tolerance`), as the clause the limit note ends with; "" when e0 is monotone to within it.
/// Such a search cannot converge, however long. (Test 5's 1000-sphere Cu 5 trials, first named so,
/// scatter because of the creep after the restore: restored_creep_note, which the limit note then
/// gives instead; docs/triaxial.md §6a.)
std::string non_monotone_trials_note(const std::vector<PrepIteration>& trials, double tolerance, std::string_view parameter);

/// Where friction-adjusted trials compacted on by more than `tolerance` after μ_test was restored
/// (e0 below e_restored), the clause the limit note adds: the spread of that compaction and how
/// many trials were still moving when their servo stopped (neither converged nor settled). Where
/// a trial was at the target when μ_test came back and denser than it at p0', it adds that μ_prep
/// does not set e0 — the creep with the test friction does — and that the box does not keep the
/// state it is prepared in once the test friction is back (Table 2 test 5's 1000-sphere box:
/// docs/triaxial.md §6a). "" when no trial crept that far.
std::string restored_creep_note(const std::vector<PrepIteration>& trials, double target, double tolerance);

/// Radius expansion with fixed walls at a constant relative rate per step, ending exactly at
/// void ratio `e_target` (the last step takes the exact remaining factor). If `snapshot_at` is
/// given and the void ratio passes below it, `on_snapshot` is called once at that step.
Expected<std::uint64_t> expand_to_void_ratio(dem::World& world, double e_target, double rate,
                                             std::optional<double> snapshot_at = {},
                                             const std::function<Expected<void>(dem::World&)>& on_snapshot = {});

/// Numerical index void ratios of a grading (SPEC §9, docs/specimens.md §index): e_min by
/// frictionless isotropic compression, e_max by compression with a high friction from a loose
/// state, both to a low stress.
struct IndexVoidRatioDef {
  grading::GradingCurve grading;
  std::size_t spheres = 2000;
  double stress = 10e3;           ///< [Pa]
  double mu_high = 1.0;           ///< friction for e_max
  double density = 2500.0;
  /// Mass scaling of the fines as in SpecimenDef (explicit, recorded): the index void ratios of a
  /// mass-scaled specimen are measured with the same scaling.
  double mass_scaling_d_m = 0;
  std::uint64_t seed = 1;
  dem::WorldDef world;            ///< stiffness, damping, threads (μ replaced)
  double loose_void_ratio = 1.5;  ///< the expansion's end state, before the growth [-]
  bool with_e_max = true;         ///< false: e_min only
  /// Inertial-number cap of the growth (GrowthDef::inertial_number, from the loose state on):
  /// at a low stress an uncapped growth reaches the stress by impacts far from jamming.
  double growth_inertial_number = 1e-3;
  /// Each compaction ends at the SPEC §7 equilibrium or, if it creeps on without meeting the
  /// unbalanced criterion (frictionless packings do, for millions of steps), once e changes by
  /// less than settle_e_change over settle_inertial_times inertial times d̄·sqrt(ρ/σ) with the
  /// stress on target (CompactionDef::settle_window).
  double settle_inertial_times = 100;
  double settle_e_change = 1e-4;
  /// The compaction runs at max(stress, compaction_stress) and is then unloaded to `stress` by
  /// the servo. Grains this stiff are in the rigid limit at either stress (k_n/(σ·d) = 8e4 at
  /// 400 kPa, 3e6 at 10 kPa), where the packing that forms depends on μ and the inertial
  /// number, not on σ; but the inertial time d̄·sqrt(ρ/σ), and with it the steps a compaction
  /// takes, falls as 1/sqrt(σ). Unloading changes e by the overlaps only (≈ σ/(k_n/d) ≈ 1e-5).
  double compaction_stress = 400e3;  ///< [Pa]; ≤ stress: compacted at `stress` directly
  /// Servo steps at most per compaction phase; a compaction that reaches it ends "step cap",
  /// and its creep rate says how far from rest it still was.
  std::uint64_t max_steps = 5'000'000;
  const std::atomic<bool>* stop = nullptr;  ///< set: ends at the next check with "interrupted"
};
struct IndexVoidRatios {
  double e_min = 0, e_max = 0;
  /// How each compaction ended: "equilibrium" (SPEC §7 tolerances), "settled" or "step cap".
  std::string e_min_end, e_max_end;
  double phi_max = 0, phi_min = 0;   ///< solid fractions 1/(1+e)
  /// The same in the measurement sphere (MeasurementSphere: without the wall layers).
  /// NaN where the box holds no measurement sphere (MeasurementSphere).
  double e_min_measurement_sphere = std::numeric_limits<double>::quiet_NaN();
  double e_max_measurement_sphere = std::numeric_limits<double>::quiet_NaN();
  /// How far each compaction was from rest when it ended: the volumetric creep rate over its
  /// last window [1/s] (compression positive, CompactionReport::creep_rate), that window [steps],
  /// and the change of e it implies over one settle window (≈ 0 at equilibrium; a "step cap"
  /// end with a change above settle_e_change was still compacting).
  double e_min_creep_rate = 0, e_max_creep_rate = 0;
  std::uint64_t e_min_creep_steps = 0, e_max_creep_steps = 0;
  double e_min_change_per_window = 0, e_max_change_per_window = 0;
  double e_min_unbalanced = 0, e_max_unbalanced = 0;  ///< max/mean unbalanced ratio at the end
  /// Coordination number without rattlers at the end (Measures::coordination_no_rattlers); NaN
  /// in a record written before it was kept.
  double e_min_coordination = 0, e_max_coordination = 0;
  std::uint64_t settle_window = 0;  ///< [steps]
  double box_length = 0;            ///< side of the (cubic) box at e_min [m]
  double d_max = 0, d50 = 0;        ///< of the spheres [m]
  double time_step = 0;             ///< [s]
  std::uint64_t steps = 0;
  double wall_seconds = 0;
};
Expected<IndexVoidRatios> index_void_ratios(const IndexVoidRatioDef& def, const Logger& log = {});

/// Compacts a prepared cloud with friction μ during growth to `stress`, then servo (tolerances
/// of `prep_phase`), then the law's μ restored and servo again (SPEC §7 tolerances of
/// `compaction`). Used by FrictionAdjusted and by index_void_ratios. A prep_phase.stop_void_ratio
/// > 0 arrests the μ phase (the growth or its servo) where e reaches it; the report's
/// stopped_at_void_ratio says whether it did.
/// `progress(phase, step, measures)` is called once when the growth ends (phase "growth") and at
/// the servo's checks (phase "servo" with
/// μ_prep, "servo-restored" with the law's μ).
using CompactionProgress = std::function<void(const char*, std::uint64_t, const dem::Measures&)>;
struct FrictionCompactionReport : CompactionReport {
  double void_ratio_at_restore = 0;  ///< when the law's μ was restored (the μ phase's end)
};
Expected<FrictionCompactionReport> compact_with_friction(dem::World& world, double mu_prep, double stress,
                                                 const control::GrowthDef& growth, const CompactionDef& prep_phase,
                                                 const CompactionDef& compaction,
                                                 const CompactionProgress& progress = {});

/// D_r = (e_max − e)/(e_max − e_min).
double relative_density(double e, double e_max, double e_min);

/// When is a specimen a sample, not a handful of grains (docs/specimens.md §8)? Its shortest box
/// side must hold at least `min_box_over_d_max` of its largest grains, so that no grain spans a
/// sizeable part of the box and a central measurement sphere one d_max clear of the walls has
/// room (radius ≥ 1.5 d_max at 5), and at least `min_box_over_d50` median grains, so that the
/// looser wall layers (about one d50 thick) are a small part of the volume (≤ about 40 % of it at
/// 10: (1 − 2/10)³ = 0.51 of the box is more than one d50 from every wall). Table 2 meets it for
/// tests 1, 2, 3 and 5 (12, 12, 20, 10 mm boxes: 12.6, 12.6, 16.7, 5 d_max) and test 4
/// (16 mm, 7.1 d_max of the log-linear Cu 2.5 curve).
struct SizeRule {
  double min_box_over_d_max = 5.0;
  double min_box_over_d50 = 10.0;
};
struct SizeCheck {
  double box_over_d_max = 0, box_over_d50 = 0;
  bool representative = false;
};
SizeCheck check_size(double shortest_side, double d_max, double d50, const SizeRule& rule = {});
/// The fewest spheres of a grading (number-mean sphere volume `mean_volume`) at void ratio e
/// whose cubic box meets the rule.
std::size_t spheres_for_size_rule(double d_max, double d50, double mean_volume, double e, const SizeRule& rule = {});

/// A rest check (control/rest.hpp) as specimen.json and summary.json hold it (kPa).
nlohmann::json rest_check_json(const control::RestCheck& r);

// ---- Saving -------------------------------------------------------------------------------

/// The facts as specimen.json holds them (SI units with unit suffixes in the names, compression
/// positive).
nlohmann::json facts_json(const SpecimenFacts& f);
/// Reads the facts back from facts_json()'s object; `source` names it in the error.
Expected<SpecimenFacts> facts_from_json(const nlohmann::json& j, std::string_view source);
/// The same from JSON text (a specimen.json file's contents).
Expected<SpecimenFacts> parse_facts_json(std::string_view text, std::string_view source);

/// Writes DIR/specimen.ckpt (World checkpoint, contact history included) and
/// DIR/specimen.json (facts). DIR must exist; existing files are not overwritten.
Expected<void> save_specimen(const Specimen& s, const std::filesystem::path& dir);
Expected<Specimen> load_specimen(const std::filesystem::path& dir);

}  // namespace grainlab::packing
