#pragma once
// The set of contact laws the engine can run. The engine visits the variant once per step and
// runs a loop specialised for the chosen law (no virtual call per contact).
//
// To add a law (Hertz–Mindlin, rolling resistance, ...): write its struct in dem/laws/ with the
// members of LinearSpringCoulomb (validate, force, elastic_energy, max_*_stiffness), add it to
// the variant below, and add one row to the table in laws/law_registry.cpp. Nothing else changes.
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "core/expected.hpp"
#include "dem/laws/linear_spring_coulomb.hpp"

namespace grainlab::dem {

using ContactLaw = std::variant<LinearSpringCoulomb>;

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
/// gives `l` back.
LawParams contact_law_params(const ContactLaw& law);

/// The law's Coulomb friction coefficient, and the same law with another one (a preparation
/// that compacts with a different friction, a wall law from the sphere law).
double friction(const ContactLaw& law);
ContactLaw with_friction(ContactLaw law, double mu);

Expected<void> validate(const ContactLaw& law);
double max_normal_stiffness(const ContactLaw& law);
double max_tangential_stiffness(const ContactLaw& law);

}  // namespace grainlab::dem
