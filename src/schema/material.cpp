#include "schema/material.hpp"

#include <algorithm>
#include <vector>

#include <fmt/format.h>

namespace grainlab::schema {
namespace {

using config::Range;

Range range_of(const dem::LawKey& k) {
  Range r;
  r.lo = k.lo;
  r.hi = k.hi;
  r.lo_open = k.lo_open;
  r.hi_open = k.hi_open;
  r.bounded_lo = r.bounded_hi = true;
  return r;
}

}  // namespace

Expected<MaterialDef> read_material(config::Config& c, const std::string& table) {
  const std::string t = table + ".";
  MaterialDef m;
  auto number = [&](const char* key, double& out, const Range& r) -> Expected<void> {
    auto v = c.number(t + key, out, r);
    if (!v) return v.error();
    out = *v;
    return {};
  };
#define GRAINLAB_TRY(expr) \
  if (auto r_ = (expr); !r_) return r_.error()
  GRAINLAB_TRY(number("density_kg_per_m3", m.density_kg_per_m3, Range::open_closed(0, 1e5)));
  // The law and its keys as the registry declares them, defaults from the law's own struct.
  // Which keys the resolved config records when the file does not give them: the stiffnesses
  // and friction always (every run's record has had them); the law's name and its optional
  // terms (dashpots, off by default) only when given, so that the records of runs made before
  // they could be set still match a re-run asking the same (summary.json's law record has all).
  std::string law_name = dem::contact_law_name(m.particle_law);
  if (c.has(t + "law")) {
    auto v = c.choice(t + "law", law_name, dem::contact_law_names());
    if (!v) return v.error();
    law_name = *v;
  }
  const std::vector<std::string> always = {"kn_N_per_m", "ks_N_per_m", "mu"};
  dem::LawParams defaults;
  if (law_name == dem::contact_law_name(m.particle_law)) defaults = dem::contact_law_params(m.particle_law);
  dem::LawParams params;
  for (const dem::LawKey& k : dem::contact_law_keys(law_name)) {
    const std::string key = t + k.name;
    if (!c.has(key) && (defaults.count(k.name) == 0 ||
                        std::find(always.begin(), always.end(), k.name) == always.end()))
      continue;
    if (k.text) {
      const auto* d = defaults.count(k.name) ? std::get_if<std::string>(&defaults.at(k.name)) : nullptr;
      // A mode is checked here, so that the error names its own line.
      auto v = k.choices.empty() ? c.string(key, d ? *d : std::string())
                                 : c.choice(key, d ? *d : k.choices.front(), k.choices);
      if (!v) return v.error();
      params[k.name] = *v;
    } else {
      const auto* d = defaults.count(k.name) ? std::get_if<double>(&defaults.at(k.name)) : nullptr;
      auto v = c.number(key, d ? *d : 0.0, range_of(k));
      if (!v) return v.error();
      params[k.name] = *v;
    }
  }
  auto law = dem::make_contact_law(law_name, params);
  if (!law) return make_error("{}: [{}]: {}", c.origin(t + "law"), table, law.error().message);
  m.particle_law = *law;
  GRAINLAB_TRY(number("mu_wall", m.mu_wall, Range::closed(0, 1e3)));
  GRAINLAB_TRY(number("damping", m.damping, Range::closed_open(0, 1)));
  GRAINLAB_TRY(number("density_scale", m.density_scale, Range::open_closed(0, 1e12)));
  GRAINLAB_TRY(number("time_step_safety", m.time_step_safety, Range::open_closed(0, 1)));
#undef GRAINLAB_TRY
  return m;
}

nlohmann::json material_json(const MaterialDef& m) {
  nlohmann::json j = {{"density_kg_per_m3", m.density_kg_per_m3}, {"law", dem::contact_law_name(m.particle_law)}};
  for (const auto& [key, value] : dem::contact_law_params(m.particle_law))
    std::visit([&, k = key](const auto& v) { j[k] = v; }, value);
  j["mu_wall"] = m.mu_wall;
  j["damping"] = m.damping;
  j["density_scale"] = m.density_scale;
  j["time_step_safety"] = m.time_step_safety;
  return j;
}

void apply_material(const MaterialDef& m, dem::WorldDef& w) {
  w.particle_law = m.particle_law;
  w.wall_law = m.wall_law();
  w.local_damping = m.damping;
  w.density_scale = m.density_scale;
  w.time_step_safety = m.time_step_safety;
}

Expected<void> check_renamed(const config::Config& c, const std::vector<RenamedKey>& renamed) {
  std::string msg;
  for (const RenamedKey& r : renamed)
    if (c.has(r.old_key))
      msg += fmt::format("{}{}: {} is now {} (one key per quantity in every grainlab file)", msg.empty() ? "" : "\n",
                         c.origin(r.old_key), r.old_key, r.new_key);
  if (msg.empty()) return {};
  return make_error("{}", msg);
}

}  // namespace grainlab::schema
