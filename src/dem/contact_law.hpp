#pragma once
// The set of contact laws the engine can run. The engine visits the variant once per step and
// runs a loop specialised for the chosen law (no virtual call per contact).
//
// To add a law: write its struct in dem/laws/ with the members of LinearSpringCoulomb
// (validate, force, elastic_energy, normal_stiffness, tangential_stiffness, overlap_at_force,
// normal_viscosity, critical_time_step, uses_contact_radius, uses_effective_mass, and a
// RollingResistance `rolling`, which the engine applies with the law's tangential stiffness),
// add it to the variant below,
// and add one row to the table in laws/law_registry.cpp (and its index to the checkpoint's
// read_law). Nothing else changes.
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "core/expected.hpp"
#include "dem/laws/hertz_mindlin.hpp"
#include "dem/laws/linear_spring_coulomb.hpp"

namespace grainlab::dem {

using ContactLaw = std::variant<LinearSpringCoulomb, HertzMindlin>;

/// Parameter values by key, as read from a config table (numbers, or strings for modes). The
/// keys are the config keys, units in their names (kn_N_per_m), the same in every file grainlab
/// reads or writes (study and prepare tables, summary.json, specimen.json).
using LawParams = std::map<std::string, std::variant<double, std::string>>;

/// One parameter of a law, as a config reader asks for it: a number within [lo, hi] (open ends
/// where said), or a text (a mode).
struct LawKey {
  const char* name;
  bool text = false;
  double lo = 0, hi = 0;
  bool lo_open = false, hi_open = false;
  const char* meaning = "";
  std::vector<std::string> choices = {};  ///< a text key: its allowed values
};

/// Builds a law from its registry name (e.g. "linear") and parameters; unknown names, unknown
/// keys and invalid values are errors naming the key. Absent keys keep the law's defaults.
Expected<ContactLaw> make_contact_law(const std::string& name, const LawParams& params);

/// The law a config gets when it names none: the registry's first row ("linear") at its defaults.
ContactLaw default_contact_law();

/// Names of all registered laws.
std::vector<std::string> contact_law_names();
/// The keys of a registered law (empty for an unknown name).
std::vector<LawKey> contact_law_keys(const std::string& name);
/// The registry name of a law ("linear").
std::string contact_law_name(const ContactLaw& law);
/// Every parameter of a law by its key: make_contact_law(contact_law_name(l), contact_law_params(l))
/// gives `l` back. The rolling-resistance keys are written only where they differ from "none"
/// (absent keys read as their defaults), so that a law without it is recorded as before.
LawParams contact_law_params(const ContactLaw& law);

/// The law's Coulomb friction coefficient, and the same law with another one (a preparation
/// that compacts with a different friction, a wall law from the sphere law).
double friction(const ContactLaw& law);
ContactLaw with_friction(ContactLaw law, double mu);

/// The law's rolling resistance (off unless its rolling_friction > 0), and the same law without
/// it (the wall law: a wall is a smooth plane).
const RollingResistance& rolling_resistance(const ContactLaw& law);
ContactLaw without_rolling(ContactLaw law);
/// The same law with another rolling resistance.
ContactLaw with_rolling(ContactLaw law, const RollingResistance& rolling);
/// Tangential stiffness at overlap δ of a contact of effective radius R* [N/m].
double tangential_stiffness(const ContactLaw& law, double delta, double r_eff);

Expected<void> validate(const ContactLaw& law);
/// Tangent normal stiffness at overlap δ of a contact of effective radius R* [N/m].
double normal_stiffness(const ContactLaw& law, double delta, double r_eff);
/// The overlap at which a contact of effective radius R* carries the normal force f [m]
/// (the servos' and the growth's gain estimates, the stiffness-number check).
double overlap_at_force(const ContactLaw& law, double f, double r_eff);
/// Normal dashpot coefficient of a contact at overlap δ, effective radius R* and mass m* [N·s/m].
double normal_viscosity(const ContactLaw& law, double delta, double r_eff, double m_eff);
/// What one step of a servo sees of a contact carrying force f: its stiffness plus its normal
/// dashpot over Δt (a boundary moved by Δx within one step raises the force by
/// (k + c/Δt)·Δx at once, the dashpot's share without delay) [N/m].
double one_step_stiffness_at_force(const ContactLaw& law, double f, double r_eff, double m_eff, double dt);
/// The law's time-step bound for a sphere of mass m, moment of inertia I and radius r [s].
double critical_time_step(const ContactLaw& law, double m, double inertia, double r);
/// The stiffness of a contact of effective radius R* carrying force f: normal_stiffness at
/// overlap_at_force [N/m] (the linear law: k_n).
double stiffness_at_force(const ContactLaw& law, double f, double r_eff);

}  // namespace grainlab::dem
