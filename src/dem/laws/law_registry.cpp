// The registry of contact laws: config name -> factory. Adding a law = one struct in dem/laws/,
// one alternative in ContactLaw (dem/contact_law.hpp) and one row in `registry` below.
#include <functional>
#include <set>
#include <vector>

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

// The rolling-resistance keys every law carries (dem/laws/rolling_resistance.hpp).
Expected<void> read_rolling(ParamReader& rd, RollingResistance& rr) {
  GRAINLAB_TRY(rd.number("rolling_friction", rr.mu_r));
  GRAINLAB_TRY(rd.number("rolling_stiffness_factor", rr.stiffness_factor));
  GRAINLAB_TRY(rd.number("rolling_damping", rr.damping));
  return {};
}

Expected<ContactLaw> make_linear(const LawParams& p) {
  LinearSpringCoulomb law;
  ParamReader rd{p, {}};
  GRAINLAB_TRY(rd.number("kn_N_per_m", law.k_n));
  GRAINLAB_TRY(rd.number("ks_N_per_m", law.k_s));
  GRAINLAB_TRY(rd.number("mu", law.mu));
  GRAINLAB_TRY(rd.number("damping_normal", law.damping_normal));
  GRAINLAB_TRY(rd.number("damping_shear", law.damping_shear));
  std::string mode = "full";
  GRAINLAB_TRY(rd.text("dashpot_mode", mode));
  if (mode == "full") law.dashpot_mode = DashpotMode::Full;
  else if (mode == "no_tension") law.dashpot_mode = DashpotMode::NoTension;
  else return make_error("contact law key 'dashpot_mode' must be \"full\" or \"no_tension\", got \"{}\"", mode);
  GRAINLAB_TRY(read_rolling(rd, law.rolling));
  GRAINLAB_TRY(rd.no_unknown_keys("linear"));
  GRAINLAB_TRY(law.validate());
  return ContactLaw{law};
}

Expected<ContactLaw> make_hertz_mindlin(const LawParams& p) {
  HertzMindlin law;
  ParamReader rd{p, {}};
  GRAINLAB_TRY(rd.number("youngs_modulus_Pa", law.youngs_modulus));
  GRAINLAB_TRY(rd.number("poisson_ratio", law.poisson_ratio));
  GRAINLAB_TRY(rd.number("mu", law.mu));
  GRAINLAB_TRY(rd.number("restitution", law.restitution));
  GRAINLAB_TRY(read_rolling(rd, law.rolling));
  GRAINLAB_TRY(rd.no_unknown_keys("hertz_mindlin"));
  GRAINLAB_TRY(law.validate());
  return ContactLaw{law};
}
#undef GRAINLAB_TRY

const LawKey rolling_keys[] = {
    {"rolling_friction", false, 0, 10, false, false, "rolling friction coefficient mu_r [-] (0: none; limit mu_r*R*F_n)"},
    {"rolling_stiffness_factor", false, 0, 10, true, false, "rolling stiffness k_r = factor*k_s*R*^2 [-]"},
    {"rolling_damping", false, 0, 1, false, true, "rolling dashpot, critical damping ratio [-]"},
};
std::vector<LawKey> with_rolling_keys(std::vector<LawKey> keys) {
  keys.insert(keys.end(), std::begin(rolling_keys), std::end(rolling_keys));
  return keys;
}

// The rolling keys are written only where they differ from "none", so that the records (and
// the cache keys built from them) of a law without rolling resistance read as before it existed.
void add_rolling_params(LawParams& p, const RollingResistance& rr) {
  const RollingResistance none;
  if (rr.mu_r == none.mu_r && rr.stiffness_factor == none.stiffness_factor && rr.damping == none.damping) return;
  p["rolling_friction"] = rr.mu_r;
  p["rolling_stiffness_factor"] = rr.stiffness_factor;
  p["rolling_damping"] = rr.damping;
}

// The upper stiffness bound is a sanity range, not physics: 1e12 N/m is far stiffer than any
// grain a time step could resolve, and a value beyond it is a unit slip (e.g. Pa for N/m).
const std::vector<LawKey> linear_keys = with_rolling_keys({
    {"kn_N_per_m", false, 0, 1e12, true, false, "normal contact stiffness [N/m]"},
    {"ks_N_per_m", false, 0, 1e12, true, false, "tangential contact stiffness [N/m]"},
    {"mu", false, 0, 1e3, false, false, "Coulomb friction coefficient [-]"},
    {"damping_normal", false, 0, 1, false, true, "normal dashpot, critical damping ratio [-]"},
    {"damping_shear", false, 0, 1, false, true, "shear dashpot, critical damping ratio [-]"},
    {"dashpot_mode", true, 0, 0, false, false, "\"full\" or \"no_tension\" (clamp the damped normal force at 0)",
     {"full", "no_tension"}},
});

// E up to 1e13 Pa: stiffer than diamond (1.2e12) is a unit slip.
const std::vector<LawKey> hertz_mindlin_keys = with_rolling_keys({
    {"youngs_modulus_Pa", false, 0, 1e13, true, false, "Young's modulus of the grains [Pa]"},
    {"poisson_ratio", false, 0, 0.5, false, true, "Poisson's ratio of the grains [-]"},
    {"mu", false, 0, 1e3, false, false, "Coulomb friction coefficient [-]"},
    {"restitution", false, 0, 1, true, false, "coefficient of restitution [-] (1: undamped)"},
});

LawParams hertz_mindlin_params(const HertzMindlin& l) {
  LawParams p = {{"youngs_modulus_Pa", l.youngs_modulus},
                 {"poisson_ratio", l.poisson_ratio},
                 {"mu", l.mu},
                 {"restitution", l.restitution}};
  add_rolling_params(p, l.rolling);
  return p;
}

LawParams linear_params(const LinearSpringCoulomb& l) {
  LawParams p = {{"kn_N_per_m", l.k_n},
                 {"ks_N_per_m", l.k_s},
                 {"mu", l.mu},
                 {"damping_normal", l.damping_normal},
                 {"damping_shear", l.damping_shear},
                 {"dashpot_mode", std::string(l.dashpot_mode == DashpotMode::Full ? "full" : "no_tension")}};
  add_rolling_params(p, l.rolling);
  return p;
}

struct Row {
  const char* name;
  Expected<ContactLaw> (*make)(const LawParams&);
  const std::vector<LawKey>* keys;
};
const Row registry[] = {
    {"linear", &make_linear, &linear_keys},
    {"hertz_mindlin", &make_hertz_mindlin, &hertz_mindlin_keys},
};

// What each alternative of ContactLaw is called and how its parameters are written.
struct Describe {
  std::string operator()(const LinearSpringCoulomb&) const { return "linear"; }
  std::string operator()(const HertzMindlin&) const { return "hertz_mindlin"; }
};
struct Params {
  LawParams operator()(const LinearSpringCoulomb& l) const { return linear_params(l); }
  LawParams operator()(const HertzMindlin& l) const { return hertz_mindlin_params(l); }
};

}  // namespace

std::vector<LawKey> contact_law_keys(const std::string& name) {
  for (const Row& row : registry)
    if (name == row.name) return *row.keys;
  return {};
}

std::string contact_law_name(const ContactLaw& law) { return std::visit(Describe{}, law); }

LawParams contact_law_params(const ContactLaw& law) { return std::visit(Params{}, law); }

double friction(const ContactLaw& law) {
  return std::visit([](const auto& l) { return l.mu; }, law);
}

ContactLaw with_friction(ContactLaw law, double mu) {
  std::visit([&](auto& l) { l.mu = mu; }, law);
  return law;
}

const RollingResistance& rolling_resistance(const ContactLaw& law) {
  return std::visit([](const auto& l) -> const RollingResistance& { return l.rolling; }, law);
}

ContactLaw with_rolling(ContactLaw law, const RollingResistance& rolling) {
  std::visit([&](auto& l) { l.rolling = rolling; }, law);
  return law;
}

ContactLaw without_rolling(ContactLaw law) { return with_rolling(std::move(law), RollingResistance{}); }

double tangential_stiffness(const ContactLaw& law, double delta, double r_eff) {
  return std::visit([&](const auto& l) { return l.tangential_stiffness(delta, r_eff); }, law);
}

Expected<ContactLaw> make_contact_law(const std::string& name, const LawParams& params) {
  for (const Row& row : registry)
    if (name == row.name) return row.make(params);
  std::string known;
  for (const Row& row : registry) known += std::string(known.empty() ? "" : ", ") + row.name;
  return make_error("unknown contact law '{}' (known: {})", name, known);
}

ContactLaw default_contact_law() { return registry[0].make({}).value(); }

std::vector<std::string> contact_law_names() {
  std::vector<std::string> names;
  for (const Row& row : registry) names.emplace_back(row.name);
  return names;
}

Expected<void> validate(const ContactLaw& law) {
  return std::visit([](const auto& l) { return l.validate(); }, law);
}
double normal_stiffness(const ContactLaw& law, double delta, double r_eff) {
  return std::visit([&](const auto& l) { return l.normal_stiffness(delta, r_eff); }, law);
}
double overlap_at_force(const ContactLaw& law, double f, double r_eff) {
  return std::visit([&](const auto& l) { return l.overlap_at_force(f, r_eff); }, law);
}
double normal_viscosity(const ContactLaw& law, double delta, double r_eff, double m_eff) {
  return std::visit([&](const auto& l) { return l.normal_viscosity(delta, r_eff, m_eff); }, law);
}
double one_step_stiffness_at_force(const ContactLaw& law, double f, double r_eff, double m_eff, double dt) {
  return std::visit(
      [&](const auto& l) {
        const double d = l.overlap_at_force(f, r_eff);
        return l.normal_stiffness(d, r_eff) + l.normal_viscosity(d, r_eff, m_eff) / dt;
      },
      law);
}
double critical_time_step(const ContactLaw& law, double m, double inertia, double r) {
  return std::visit([&](const auto& l) { return l.critical_time_step(m, inertia, r); }, law);
}
double stiffness_at_force(const ContactLaw& law, double f, double r_eff) {
  return std::visit([&](const auto& l) { return l.normal_stiffness(l.overlap_at_force(f, r_eff), r_eff); }, law);
}

}  // namespace grainlab::dem
