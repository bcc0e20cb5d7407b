#pragma once
// Contact laws for the tests outside dem, built and read through dem's registry by the keys of a
// material table ("linear": kn_N_per_m, ks_N_per_m, mu, ...), as the code under test builds them:
// no law struct is named outside dem (docs/dem.md, "Adding a contact law").
#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <variant>

#include "dem/contact_law.hpp"

namespace grainlab::test {

/// The linear spring–Coulomb law with these stiffnesses [N/m] and friction.
inline dem::ContactLaw linear_law(double kn_N_per_m, double ks_N_per_m, double mu) {
  auto law = dem::make_contact_law("linear", {{"kn_N_per_m", kn_N_per_m}, {"ks_N_per_m", ks_N_per_m}, {"mu", mu}});
  EXPECT_TRUE(law) << law.error().message;
  return law ? *law : dem::default_contact_law();
}

/// A numeric key of a law as the registry writes it (NaN, and a test failure, if it has none).
inline double law_number(const dem::ContactLaw& law, const std::string& key) {
  const dem::LawParams p = dem::contact_law_params(law);
  const auto it = p.find(key);
  if (it == p.end() || !std::holds_alternative<double>(it->second)) {
    ADD_FAILURE() << "law '" << dem::contact_law_name(law) << "' has no numeric key '" << key << "'";
    return std::numeric_limits<double>::quiet_NaN();
  }
  return std::get<double>(it->second);
}

/// A text key of a law (e.g. dashpot_mode).
inline std::string law_text(const dem::ContactLaw& law, const std::string& key) {
  const dem::LawParams p = dem::contact_law_params(law);
  const auto it = p.find(key);
  return it != p.end() && std::holds_alternative<std::string>(it->second) ? std::get<std::string>(it->second) : "";
}

}  // namespace grainlab::test
