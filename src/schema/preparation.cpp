#include "schema/preparation.hpp"

#include <cstdint>

namespace grainlab::schema {
namespace {

using config::Range;

#define GRAINLAB_GET(var, expr)    \
  {                                \
    auto v_ = (expr);              \
    if (!v_) return v_.error();    \
    var = *v_;                     \
  }

// A count of steps: an integer key, or (the step caps, where 4e5 is the natural way to write
// it) a number kept as an integer. As prepare has always read them.
Expected<std::uint64_t> int_steps(config::Config& c, const std::string& key, std::uint64_t def, double hi) {
  auto v = c.integer(key, static_cast<std::int64_t>(def), Range::closed(1, hi));
  if (!v) return v.error();
  return static_cast<std::uint64_t>(*v);
}
Expected<std::uint64_t> number_steps(config::Config& c, const std::string& key, std::uint64_t def, double hi) {
  auto v = c.number(key, static_cast<double>(def), Range::closed(1, hi));
  if (!v) return v.error();
  return static_cast<std::uint64_t>(*v);
}

}  // namespace

Expected<void> read_preparation(config::Config& c, const std::string& table, packing::SpecimenDef& d) {
  const std::string t = table + ".";
  std::int64_t iters = 0;
  GRAINLAB_GET(iters, c.integer(t + "max_iterations", d.max_iterations, Range::closed(1, 100)));
  d.max_iterations = static_cast<int>(iters);
  GRAINLAB_GET(d.expansion_rate, c.number(t + "expansion_rate", d.expansion_rate, Range::open(0, 0.1)));
  GRAINLAB_GET(d.relax_unbalanced, c.number(t + "relax_unbalanced", d.relax_unbalanced, Range::positive()));
  GRAINLAB_GET(d.relax_max_steps, int_steps(c, t + "relax_max_steps", d.relax_max_steps, 1e10));
  GRAINLAB_GET(d.check_every, int_steps(c, t + "check_every", d.check_every, 1e6));
  GRAINLAB_GET(d.first_pre_offset, c.number(t + "first_pre_offset", d.first_pre_offset, Range::open(-0.5, 0.5)));
  GRAINLAB_GET(d.friction_loose_offset,
               c.number(t + "friction_loose_offset", d.friction_loose_offset, Range::open(0, 3)));
  GRAINLAB_GET(d.growth.max_rate, c.number(t + "growth_max_rate", d.growth.max_rate, Range::open(0, 0.1)));
  GRAINLAB_GET(d.growth.relaxation, c.number(t + "growth_relaxation", d.growth.relaxation, Range::open_closed(0, 1)));
  GRAINLAB_GET(d.prep_unbalanced, c.number(t + "prep_unbalanced", d.prep_unbalanced, Range::positive()));
  GRAINLAB_GET(d.prep_max_steps, number_steps(c, t + "prep_max_steps", d.prep_max_steps, 1e12));
  GRAINLAB_GET(d.creep_max_steps, number_steps(c, t + "creep_max_steps", d.creep_max_steps, 1e12));
  GRAINLAB_GET(d.arrest_offset, c.number(t + "arrest_offset", d.arrest_offset, Range::closed(0, 0.1)));
  GRAINLAB_GET(d.growth.inertial_number,
               c.number(t + "growth_inertial_number", d.growth.inertial_number, Range::closed_open(0, 1)));
  GRAINLAB_GET(d.friction_first_guess,
               c.number(t + "friction_first_guess", d.friction_first_guess, Range::closed(0, 10)));
  GRAINLAB_GET(d.friction_prior_slope, c.number(t + "friction_prior_slope", d.friction_prior_slope, Range::positive()));
  return {};
}

nlohmann::json preparation_json(const packing::SpecimenDef& d) {
  return {{"max_iterations", d.max_iterations},
          {"expansion_rate", d.expansion_rate},
          {"relax_unbalanced", d.relax_unbalanced},
          {"relax_max_steps", d.relax_max_steps},
          {"check_every", d.check_every},
          {"first_pre_offset", d.first_pre_offset},
          {"friction_loose_offset", d.friction_loose_offset},
          {"growth_max_rate", d.growth.max_rate},
          {"growth_relaxation", d.growth.relaxation},
          {"prep_unbalanced", d.prep_unbalanced},
          {"prep_max_steps", d.prep_max_steps},
          {"creep_max_steps", d.creep_max_steps},
          {"arrest_offset", d.arrest_offset},
          {"growth_inertial_number", d.growth.inertial_number},
          {"friction_first_guess", d.friction_first_guess},
          {"friction_prior_slope", d.friction_prior_slope}};
}

#undef GRAINLAB_GET

}  // namespace grainlab::schema
