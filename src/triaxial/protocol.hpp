#pragma once
#include <atomic>
// The triaxial protocol (SPEC §7; axis z axial, x and y lateral; compression positive), in the
// wall box or the periodic cell (dem::World::periodic; the boundary is driven through
// control/stress_servo.hpp, so every step below reads the same for both).
//
//   1. Isotropic consolidation: every axis under the stress servo (control::StressServo: per step a
//      wall takes `relaxation` of the displacement A·Δσ/(N_c·k_n) that would remove its stress
//      error, capped at `max_wall_speed`; a cell axis the strain its affine stiffness estimate
//      gives, capped at 2·max_wall_speed/L) until every axis is within `stress_tolerance` of p0'
//      and the unbalanced ratio (max |ΣF| / mean contact force) is below `unbalanced_tolerance`.
//   2. Shear at a constant axial strain rate ε̇ (top and bottom walls move at ∓ε̇·L_z0/2, so
//      the specimen's centre stays put; a cell shortens at the same dL_z/dt = −ε̇·L_z0):
//      - CIDC (drained): the four lateral walls keep σ_xx = σ_yy = p0' by the same servo.
//      - CIUC (undrained = constant volume): at the end of every step the lateral wall positions
//        (cell edges) are SET so that L_x·L_y·L_z = V0 exactly with equal lateral strains
//        (L_x/L_x0 = L_y/L_y0), and their velocities (the cell's L_xx, L_yy) are set so that the
//        engine's own advance of the next step lands on the next exact position (only round-off
//        is corrected). Δu = p0' − σ3'.
//   The rate is given directly or as a target inertial number I = ε̇·d50·√(ρ/p0'), with ρ the
//   (scaled) particle density that the dynamics see. Every history row records the current I
//   (with the current p'); the maximum is reported and a warning is due above 1e-3.
//
// The shear controller runs as an end-of-step hook of the World. Its whole state is a plain
// struct (ShearState) plus the history rows, saved next to the World checkpoint, so that a
// resumed test continues bit-identically.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/expected.hpp"
#include "control/consolidation.hpp"
#include "dem/world.hpp"

namespace grainlab::triaxial {

enum class Drainage { Drained, Undrained };
std::string_view to_string(Drainage d);          ///< "CIDC" / "CIUC"
Expected<Drainage> parse_drainage(std::string_view s);  ///< CIDC|drained, CIUC|undrained

/// Wall servo settings (SPEC §7). Gain = relaxation · A / (N_c · k_n · Δt) [m/s per Pa].
struct ServoSettings {
  double relaxation = control::ServoGains{}.relaxation;         ///< fraction of the estimated correction taken per step [-] in (0, 1]
  double max_wall_speed = control::ServoGains{}.max_wall_speed; ///< cap on each wall's speed [m/s]
  /// Shear (CIDC lateral walls) only: integral time of the servo in steps; the wall velocity is
  /// v = v_P + v_I with v_I ← v_I + v_P / integral_steps, which removes the steady lag of a
  /// proportional servo behind a dilating specimen (lag ∝ strain rate). 0 = proportional only.
  double integral_steps = 200;
  Expected<void> validate() const;
};

// ---- Consolidation -------------------------------------------------------------------------

/// The study's consolidation settings (schema/stages.hpp reads them): the servo phase of
/// control::consolidate, whose defaults these are, plus the rest check and relaxation the
/// study runner does after it. servo_phase() is what consolidate() runs.
struct ConsolidationDef {
  double p0 = control::ConsolidationDef{}.target_stress;                        ///< isotropic target p0' [Pa]
  double stress_tolerance = control::ConsolidationDef{}.stress_tolerance;       ///< every axis within this relative error of p0' [-]
  double unbalanced_tolerance = control::ConsolidationDef{}.unbalanced_tolerance; ///< max-over-mean unbalanced ratio below this [-]
  ServoSettings servo;  ///< with its integral part (integral_steps = 200) in the consolidation too
  std::uint64_t max_steps = control::ConsolidationDef{}.max_steps;
  std::uint64_t check_every = control::ConsolidationDef{}.check_every;  ///< steps between convergence checks (and trace points)
  /// The settled end (control::SettleWatch; control::ConsolidationDef says when). 0 = off.
  double settle_inertial_times = control::ConsolidationDef{}.settle_inertial_times;
  double settle_e_change = control::ConsolidationDef{}.settle_e_change;
  /// After the consolidation the study runner checks that the specimen is at rest: a copy held
  /// at constant volume for this many inertial times (control::check_rest_at_constant_volume,
  /// docs/specimens.md §5). 0 = off.
  double rest_check_inertial_times = 10;
  /// Optional relaxation before the rest check (control::relax_at_constant_volume): the
  /// consolidated specimen is held at constant volume for this many inertial times with the
  /// local damping lowered to relax_damping, then consolidated to p0' again. Off (0) by default:
  /// not part of the study's protocol; for specimens that are not at rest (wide gradings,
  /// docs/specimens.md §7).
  double relax_inertial_times = 0;
  double relax_damping = 0.1;
  /// Set (SIGINT/SIGTERM): the consolidation, and a preparation run with these settings, end at
  /// their next check with the error "interrupted" (not an input: never recorded).
  const std::atomic<bool>* stop = nullptr;
  Expected<void> validate() const;
  /// The servo phase these settings ask for (the boundary set moving before the first step).
  control::ConsolidationDef servo_phase() const;
};

using ConsolidationPoint = control::ConsolidationPoint;
using ConsolidationReport = control::ConsolidationReport;
using ConsolidationProgress = std::function<void(const ConsolidationPoint&)>;

/// Runs control::consolidate with def.servo_phase() after validating def. Leaves the boundary
/// held. Not converged within max_steps is reported (converged = false), not an error.
Expected<ConsolidationReport> consolidate(dem::World& world, const ConsolidationDef& def,
                                          const ConsolidationProgress& progress = {});

// ---- Shear ---------------------------------------------------------------------------------

struct ShearDef {
  Drainage drainage = Drainage::Undrained;
  double p0 = 400e3;             ///< p0' [Pa]: lateral target in CIDC, reference for Δu
  double strain_rate = 0;        ///< axial strain rate ε̇ [1/s]; 0 = from inertial_number
  double inertial_number = 0;    ///< target I at p0' (used when strain_rate = 0)
  double final_strain = 0.20;    ///< stop at this ε_a [-]
  double output_interval = 1e-3; ///< ε_a between history rows [-]
  ServoSettings servo;           ///< lateral servo (CIDC)
  Expected<void> validate() const;
};

/// One history row (SI, compression positive). Column names: labdata::history_columns().
struct HistoryRow {
  double t = 0, eps_a = 0, eps_v = 0, eps_d = 0;
  double sigma1 = 0, sigma2 = 0, sigma3 = 0;  ///< σ_zz, σ_yy, σ_xx from the walls [Pa]
  double q = 0, p = 0, du = 0;                ///< q, p' with σ3 = (σ_xx+σ_yy)/2; Δu [Pa]
  double e = 0, z = 0, unbalanced_max = 0, unbalanced_mean = 0;
  double inertial = 0, kinetic = 0;           ///< I [-], kinetic energy [J]
  double q_lw = 0, p_lw = 0;                  ///< from the Love–Weber stress [Pa]
  double sliding = 0;                         ///< share of contacts at the Coulomb limit [-]
  /// q, p' and e in the central measurement sphere (dem::central_sphere_region): the interior
  /// without the wall layers [Pa], [Pa], [-]; NaN (an empty cell) when the box has no room for one.
  double q_ms = 0, p_ms = 0, e_ms = 0;
};

/// The rows as history.csv text (kPa): the columns of labdata::history_columns() (docs/analysis.md),
/// the format's one definition, which its readers use too.
std::string history_csv(const std::vector<HistoryRow>& rows);

/// Everything the controller needs to continue (plain data, saved raw for bit-identity).
struct ShearState {
  std::int32_t drainage = 1;   ///< 0 drained, 1 undrained
  double p0 = 0, rate = 0, final_strain = 0, output_interval = 0;
  double relaxation = 0, max_wall_speed = 0, wall_kn = 0, integral_steps = 0;
  double v_integral[4] = {0, 0, 0, 0};  ///< CIDC: integral part of the lateral wall speeds [m/s]
  double lx0 = 0, ly0 = 0, lz0 = 0, v0 = 0, cx = 0, cy = 0;
  double t0 = 0;               ///< world time at the start of shear [s]
  double d50 = 0, density = 0; ///< for the inertial number [m], [kg/m³]
  std::uint64_t step0 = 0;     ///< world step count at the start of shear
  std::uint64_t next_row = 1;  ///< index of the next history row (row k at ε_a = k·interval)
  double max_abs_eps_v = 0;    ///< CIUC: max |ε_v| over every step
  double max_sigma3_error = 0; ///< CIDC: max |σ_xx,yy − p0'|/p0' over the rows after ε_a = 0.1 %
  double sum_sigma3_error = 0; ///< ... and their sum (for the mean)
  std::uint64_t n_sigma3 = 0;
  double max_inertial = 0;     ///< max I over the rows
  double max_lw_deviation = 0; ///< max |p_LW − p_wall| / p_wall over the rows
};

struct ShearSummary {
  double max_abs_eps_v = 0, max_sigma3_error = 0, mean_sigma3_error = 0;
  double max_inertial = 0, max_lw_deviation = 0, strain_rate = 0;
  std::uint64_t steps = 0;
};

class ShearTest {
 public:
  /// Starts shearing the world from its current (consolidated) state: records the reference
  /// box, sets the axial wall velocities, writes row 0 and installs the controller hook.
  static Expected<ShearTest> start(dem::World& world, const ShearDef& def);
  /// Re-attaches a saved controller (see save) to a world restored from its checkpoint.
  static Expected<ShearTest> resume(dem::World& world, const std::filesystem::path& state_file);

  /// Advances until ε_a ≥ final strain, ε_a ≥ stop_strain, or max_steps steps; true when done.
  Expected<bool> advance(dem::World& world, double stop_strain, std::uint64_t max_steps);

  double eps_a(const dem::World& w) const;
  bool done(const dem::World& w) const { return eps_a(w) >= state_->final_strain; }
  const std::vector<HistoryRow>& history() const { return *rows_; }
  const ShearState& state() const { return *state_; }
  ShearSummary summary(const dem::World& w) const;
  /// Steps still needed to the final strain (at the constant rate).
  std::uint64_t remaining_steps(const dem::World& w) const;

  /// Saves the controller state and the rows (binary; doubles as raw bits).
  Expected<void> save(const std::filesystem::path& state_file) const;

  /// A history row of the current state.
  static HistoryRow measure_row(const dem::World& w, const ShearState& s);

 private:
  ShearTest() = default;
  void install(dem::World& world);
  std::shared_ptr<ShearState> state_;
  std::shared_ptr<std::vector<HistoryRow>> rows_;
};

/// Realised d50 by mass [m] and the mass-weighted (scaled) density [kg/m³] of a world.
double mass_d50(const dem::World& w);
double mean_density(const dem::World& w);
/// ε̇ from a target inertial number: I / (d50·√(ρ/p0)).
double rate_from_inertial_number(double inertial, double d50, double density, double p0);

}  // namespace grainlab::triaxial
