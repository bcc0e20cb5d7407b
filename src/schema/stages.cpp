#include "schema/stages.hpp"

#include <cstdint>

#include "schema/material.hpp"

namespace grainlab::schema {
namespace {

using config::Range;

#define GRAINLAB_TRY(expr) \
  if (auto r_ = (expr); !r_) return r_.error()

// Reads one key of `t` (with its trailing dot) into `out`, `out` being the default.
struct TableReader {
  config::Config& c;
  std::string t;
  Expected<void> number(const char* key, double& out, const Range& r) {
    auto v = c.number(t + key, out, r);
    if (!v) return v.error();
    out = *v;
    return {};
  }
  Expected<void> count(const char* key, std::uint64_t& out, const Range& r) {
    auto v = c.integer(t + key, static_cast<std::int64_t>(out), r);
    if (!v) return v.error();
    out = static_cast<std::uint64_t>(*v);
    return {};
  }
  // The servo gains: the same three keys in the consolidation and the shear tables.
  Expected<void> servo(triaxial::ServoSettings& s) {
    GRAINLAB_TRY(number("servo_relaxation", s.relaxation, Range::open_closed(0, 1)));
    GRAINLAB_TRY(number("servo_max_wall_speed_m_per_s", s.max_wall_speed, Range::positive()));
    GRAINLAB_TRY(number("servo_integral_steps", s.integral_steps, Range::non_negative()));
    return {};
  }
  Expected<void> renamed(std::initializer_list<std::pair<const char*, const char*>> keys) {
    std::vector<RenamedKey> r;
    for (const auto& [from, to] : keys) r.push_back({t + from, t + to});
    return check_renamed(c, r);
  }
};

nlohmann::json servo_json(const triaxial::ServoSettings& s) {
  return {{"servo_relaxation", s.relaxation},
          {"servo_max_wall_speed_m_per_s", s.max_wall_speed},
          {"servo_integral_steps", s.integral_steps}};
}

}  // namespace

Expected<triaxial::ConsolidationDef> read_consolidation(config::Config& c, const std::string& table,
                                                        triaxial::ConsolidationDef d) {
  TableReader r{c, table + "."};
  GRAINLAB_TRY(r.renamed({{"relaxation", "servo_relaxation"},
                          {"max_wall_speed", "servo_max_wall_speed_m_per_s"},
                          {"integral_steps", "servo_integral_steps"}}));
  GRAINLAB_TRY(r.number("stress_tolerance", d.stress_tolerance, Range::open(0, 1)));
  GRAINLAB_TRY(r.number("unbalanced_tolerance", d.unbalanced_tolerance, Range::positive()));
  GRAINLAB_TRY(r.servo(d.servo));
  GRAINLAB_TRY(r.count("max_steps", d.max_steps, Range::closed(1, 1e12)));
  GRAINLAB_TRY(r.number("settle_inertial_times", d.settle_inertial_times, Range::non_negative()));
  GRAINLAB_TRY(r.number("settle_e_change", d.settle_e_change, Range::positive()));
  GRAINLAB_TRY(r.number("rest_check_inertial_times", d.rest_check_inertial_times, Range::non_negative()));
  GRAINLAB_TRY(r.number("relax_inertial_times", d.relax_inertial_times, Range::non_negative()));
  GRAINLAB_TRY(r.number("relax_damping", d.relax_damping, Range::closed_open(0, 1)));
  return d;
}

nlohmann::json consolidation_json(const triaxial::ConsolidationDef& d) {
  nlohmann::json j = {{"stress_tolerance", d.stress_tolerance}, {"unbalanced_tolerance", d.unbalanced_tolerance}};
  j.update(servo_json(d.servo));
  j["max_steps"] = d.max_steps;
  j["settle_inertial_times"] = d.settle_inertial_times;
  j["settle_e_change"] = d.settle_e_change;
  j["rest_check_inertial_times"] = d.rest_check_inertial_times;
  j["relax_inertial_times"] = d.relax_inertial_times;
  j["relax_damping"] = d.relax_damping;
  return j;
}

Expected<triaxial::ShearDef> read_shear(config::Config& c, const std::string& table, triaxial::ShearDef d) {
  TableReader r{c, table + "."};
  GRAINLAB_TRY(r.renamed({{"servo_max_wall_speed", "servo_max_wall_speed_m_per_s"}}));
  // Up to 1 GPa: far above any soil test; a larger p0′ is a unit slip (Pa given as kPa).
  double p0_kpa = d.p0 / 1e3;
  GRAINLAB_TRY(r.number("p0_kPa", p0_kpa, Range::open_closed(0, 1e6)));
  d.p0 = p0_kpa * 1e3;
  GRAINLAB_TRY(r.number("final_strain", d.final_strain, Range::open(0, 0.9)));
  const std::string rate_key = r.t + "strain_rate_per_s", inertial_key = r.t + "inertial_number";
  const bool has_rate = c.has(rate_key), has_i = c.has(inertial_key);
  if (has_rate && has_i)
    return make_error("{}: give strain_rate_per_s or inertial_number, not both", c.origin(inertial_key));
  if (has_rate || has_i) d.strain_rate = d.inertial_number = 0;
  GRAINLAB_TRY(r.number("strain_rate_per_s", d.strain_rate, Range::non_negative()));
  GRAINLAB_TRY(r.number("inertial_number", d.inertial_number, Range::non_negative()));
  GRAINLAB_TRY(r.number("output_interval", d.output_interval, Range::open_closed(0, 0.9)));
  GRAINLAB_TRY(r.servo(d.servo));
  return d;
}

nlohmann::json shear_json(const triaxial::ShearDef& d) {
  nlohmann::json j = {{"p0_kPa", d.p0 / 1e3}, {"final_strain", d.final_strain}};
  // One of the two (they exclude each other when read back).
  if (d.inertial_number > 0 && !(d.strain_rate > 0)) j["inertial_number"] = d.inertial_number;
  else j["strain_rate_per_s"] = d.strain_rate;
  j["output_interval"] = d.output_interval;
  j.update(servo_json(d.servo));
  return j;
}

#undef GRAINLAB_TRY

}  // namespace grainlab::schema
