#pragma once
// grainlab::schema — the two stages of a triaxial test: the isotropic consolidation and the
// shear (triaxial/protocol.hpp), each with one reader from a config table and one JSON writer
// with the same keys. A study reads [consolidation] and [shear] (a test's own table overrides
// the [shear] keys one by one), a calibration [consolidation], [shear] and [drained.shear] /
// [undrained.shear]; the study runner's summary.json and the calibration's objective record are
// written with the writers below, so each setting has one name everywhere.
//
// [consolidation] (defaults: triaxial::ConsolidationDef, SPEC §7)
//   stress_tolerance = 0.005              every axis within this relative error of p0′
//   unbalanced_tolerance = 1e-3           max/mean unbalanced force ratio below this
//   servo_relaxation = 0.5                fraction of the servo's estimated correction per step
//   servo_max_wall_speed_m_per_s = 0.5    cap on a wall's speed (a cell axis: 2·cap/L as a rate)
//   servo_integral_steps = 200            integral time of the servo in steps (0 = off)
//   max_steps = 5e7                       step cap
//   settle_inertial_times = 100           the settled end (0 = off) …
//   settle_e_change = 1e-5                … when e changes by less than this over that window
//   rest_check_inertial_times = 10        the rest check after it (0 = off)
//   relax_inertial_times = 0              optional relaxation before the rest check (0 = off)
//   relax_damping = 0.1                   local damping during that relaxation
//
// [shear] (p0′ is the test's confining stress and the consolidation's target)
//   p0_kPa = 400                          p0′
//   final_strain = 0.20                   ε_a at the end
//   strain_rate_per_s = …  or  inertial_number = …   (one of them, > 0)
//   output_interval = 1e-3                ε_a between history rows
//   servo_relaxation, servo_max_wall_speed_m_per_s, servo_integral_steps: the lateral servo
//                                         of a drained test, as above
//
// Renamed keys (an old key is refused with its new name, never read silently):
//   consolidation.relaxation → consolidation.servo_relaxation, consolidation.max_wall_speed →
//   consolidation.servo_max_wall_speed_m_per_s, consolidation.integral_steps →
//   consolidation.servo_integral_steps, and in a shear table servo_max_wall_speed →
//   servo_max_wall_speed_m_per_s.
#include <string>

#include <nlohmann/json.hpp>

#include "config/config.hpp"
#include "core/expected.hpp"
#include "triaxial/protocol.hpp"

namespace grainlab::schema {

/// Reads table `table` ("consolidation") over `defaults`; p0 is not a key of this table (it is the
/// shear's p0′) and is kept from `defaults`. Errors name FILE:LINE, the key and the range.
Expected<triaxial::ConsolidationDef> read_consolidation(config::Config& c, const std::string& table,
                                                        triaxial::ConsolidationDef defaults);
/// The table's keys, every value written.
nlohmann::json consolidation_json(const triaxial::ConsolidationDef& d);

/// Reads the shear keys of table `table` ("shear", "tests.t1", "drained.shear") over `defaults`,
/// so that a test's table overrides the shared one key by key. Giving strain_rate_per_s or
/// inertial_number in `table` replaces both of the defaults' (they exclude each other). The
/// drainage is not a key here (a study test's `loading`, a calibration's table name).
Expected<triaxial::ShearDef> read_shear(config::Config& c, const std::string& table, triaxial::ShearDef defaults);
/// The table's keys (p0_kPa, final_strain, the rate or inertial number that is set, …).
nlohmann::json shear_json(const triaxial::ShearDef& d);

}  // namespace grainlab::schema
