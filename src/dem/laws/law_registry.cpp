// The registry of contact laws: config name -> factory. Adding a law = one struct in dem/laws/,
// one alternative in ContactLaw (dem/contact_law.hpp) and one row in `registry` below.
#include <functional>
#include <set>

#include "dem/contact_law.hpp"

namespace grainlab::dem {
namespace {

struct ParamReader {
  const LawParams& params;
  std::set<std::string> used;

  Expected<void> number(const char* key, double& out) {
    used.insert(key);
    auto it = params.find(key);
    if (it == params.end()) return {};
    if (const double* d = std::get_if<double>(&it->second)) {
      out = *d;
      return {};
    }
    return make_error("contact law key '{}' must be a number", key);
  }
  Expected<void> text(const char* key, std::string& out) {
    used.insert(key);
    auto it = params.find(key);
    if (it == params.end()) return {};
    if (const auto* s = std::get_if<std::string>(&it->second)) {
      out = *s;
      return {};
    }
    return make_error("contact law key '{}' must be a string", key);
  }
  Expected<void> no_unknown_keys(const std::string& law) const {
    for (const auto& [k, v] : params)
      if (!used.count(k)) return make_error("unknown key '{}' for contact law '{}'", k, law);
    return {};
  }
};

#define GRAINLAB_TRY(expr) \
  if (auto r_ = (expr); !r_) return r_.error()

Expected<ContactLaw> make_linear(const LawParams& p) {
  LinearSpringCoulomb law;
  ParamReader rd{p, {}};
  GRAINLAB_TRY(rd.number("k_n", law.k_n));
  GRAINLAB_TRY(rd.number("k_s", law.k_s));
  GRAINLAB_TRY(rd.number("mu", law.mu));
  GRAINLAB_TRY(rd.number("damping_normal", law.damping_normal));
  GRAINLAB_TRY(rd.number("damping_shear", law.damping_shear));
  std::string mode = "full";
  GRAINLAB_TRY(rd.text("dashpot_mode", mode));
  if (mode == "full") law.dashpot_mode = DashpotMode::Full;
  else if (mode == "no_tension") law.dashpot_mode = DashpotMode::NoTension;
  else return make_error("contact law key 'dashpot_mode' must be \"full\" or \"no_tension\", got \"{}\"", mode);
  GRAINLAB_TRY(rd.no_unknown_keys("linear"));
  GRAINLAB_TRY(law.validate());
  return ContactLaw{law};
}
#undef GRAINLAB_TRY

struct Row {
  const char* name;
  Expected<ContactLaw> (*make)(const LawParams&);
};
constexpr Row registry[] = {
    {"linear", &make_linear},
};

}  // namespace

Expected<ContactLaw> make_contact_law(const std::string& name, const LawParams& params) {
  for (const Row& row : registry)
    if (name == row.name) return row.make(params);
  std::string known;
  for (const Row& row : registry) known += std::string(known.empty() ? "" : ", ") + row.name;
  return make_error("unknown contact law '{}' (known: {})", name, known);
}

std::vector<std::string> contact_law_names() {
  std::vector<std::string> names;
  for (const Row& row : registry) names.emplace_back(row.name);
  return names;
}

Expected<void> validate(const ContactLaw& law) {
  return std::visit([](const auto& l) { return l.validate(); }, law);
}
double max_normal_stiffness(const ContactLaw& law) {
  return std::visit([](const auto& l) { return l.max_normal_stiffness(); }, law);
}
double max_tangential_stiffness(const ContactLaw& law) {
  return std::visit([](const auto& l) { return l.max_tangential_stiffness(); }, law);
}

}  // namespace grainlab::dem
