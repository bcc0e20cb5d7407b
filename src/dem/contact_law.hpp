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

#include "core/expected.hpp"
#include "dem/laws/linear_spring_coulomb.hpp"

namespace grainlab::dem {

using ContactLaw = std::variant<LinearSpringCoulomb>;

/// Parameter values by key, as read from a config table (numbers, or strings for modes).
using LawParams = std::map<std::string, std::variant<double, std::string>>;

/// Builds a law from its registry name (e.g. "linear") and parameters; unknown names, unknown
/// keys and invalid values are errors naming the key.
Expected<ContactLaw> make_contact_law(const std::string& name, const LawParams& params);

/// Names of all registered laws.
std::vector<std::string> contact_law_names();

Expected<void> validate(const ContactLaw& law);
double max_normal_stiffness(const ContactLaw& law);
double max_tangential_stiffness(const ContactLaw& law);

}  // namespace grainlab::dem
