#include "schema/specimen.hpp"

namespace grainlab::schema {
namespace {

using config::Range;
using Method = SpecimenRecipe::Method;

#define GRAINLAB_GET(var, expr)    \
  {                                \
    auto v_ = (expr);              \
    if (!v_) return v_.error();    \
    var = *v_;                     \
  }

}  // namespace

std::string_view to_string(Method m) {
  switch (m) {
    case Method::Friction: return "friction";
    case Method::Study: return "study";
    case Method::Growth: return "growth";
  }
  return "growth";
}

Expected<SpecimenRecipe> read_specimen_recipe(config::Config& c, const std::string& table) {
  return read_specimen_recipe(c, table, SpecimenRecipe{});
}

Expected<SpecimenRecipe> read_specimen_recipe(config::Config& c, const std::string& table,
                                              const SpecimenRecipe& defaults) {
  const std::string t = table + ".";
  SpecimenRecipe r = defaults;
  std::int64_t n = 0, seed = 0;
  GRAINLAB_GET(n, c.integer(t + "spheres", static_cast<std::int64_t>(r.spheres), Range::closed(2, 1e8)));
  r.spheres = static_cast<std::size_t>(n);
  GRAINLAB_GET(seed, c.integer(t + "seed", static_cast<std::int64_t>(r.seed), Range::closed(0, 9e15)));
  r.seed = static_cast<std::uint64_t>(seed);
  SpecimenRecipe own;  // the state keys of this table
  GRAINLAB_GET(own.e0, c.optional_number(t + "e0", Range::open(0, 3)));
  GRAINLAB_GET(own.relative_density, c.optional_number(t + "relative_density", Range::closed(0, 1)));
  GRAINLAB_GET(own.state_parameter, c.optional_number(t + "state_parameter", Range::open(-0.5, 0.5)));
  if ((own.e0 ? 1 : 0) + (own.relative_density ? 1 : 0) + (own.state_parameter ? 1 : 0) > 1)
    return make_error("{}: {}: give one of e0, relative_density and state_parameter",
                      c.origin(t + (own.e0 ? "e0" : "relative_density")), table);
  if (own.has_state()) {
    r.e0 = own.e0;
    r.relative_density = own.relative_density;
    r.state_parameter = own.state_parameter;
  }
  const Method method_default =
      !r.has_state() ? Method::Growth : defaults.has_state() ? defaults.method : Method::Friction;
  std::string method;
  GRAINLAB_GET(method, c.choice(t + "method", std::string(to_string(method_default)), {"friction", "study", "growth"}));
  r.method = method == "friction" ? Method::Friction : method == "study" ? Method::Study : Method::Growth;
  if (r.method != Method::Growth && !r.has_state())
    return make_error("{}: {}: method '{}' needs e0, relative_density or state_parameter", c.origin(t + "method"), table,
                      method);
  if (r.method == Method::Growth && (r.relative_density || r.state_parameter))
    return make_error("{}: {}: method 'growth' cannot aim at a {}; use method = \"friction\" or \"study\"",
                      c.origin(t + "method"), table, r.relative_density ? "relative_density" : "state_parameter");
  GRAINLAB_GET(r.e_tolerance, c.number(t + "e_tolerance", r.e_tolerance, Range::positive()));
  GRAINLAB_GET(r.box_mm, c.number(t + "box_mm", r.box_mm, Range::non_negative()));
  GRAINLAB_GET(r.prep_friction, c.number(t + "prep_friction", r.prep_friction));
  GRAINLAB_GET(r.prep_friction_max, c.number(t + "prep_friction_max", r.prep_friction_max, Range::closed(-1, 10)));
  GRAINLAB_GET(r.initial_solid_fraction,
               c.number(t + "initial_solid_fraction", r.initial_solid_fraction, Range::open(0, 0.6)));
  GRAINLAB_GET(r.mass_scaling_d_mm, c.number(t + "mass_scaling_d_mm", r.mass_scaling_d_mm, Range::non_negative()));
  std::string boundary;
  GRAINLAB_GET(boundary, c.choice(t + "boundary", std::string(dem::to_string(r.boundary)), {"walls", "periodic"}));
  r.boundary = boundary == "periodic" ? dem::Boundary::Periodic : dem::Boundary::Walls;
  return r;
}

nlohmann::json specimen_recipe_json(const SpecimenRecipe& r) {
  nlohmann::json j = {{"spheres", r.spheres},
                      {"seed", r.seed},
                      {"method", std::string(to_string(r.method))},
                      {"e_tolerance", r.e_tolerance},
                      {"box_mm", r.box_mm},
                      {"prep_friction", r.prep_friction},
                      {"prep_friction_max", r.prep_friction_max},
                      {"initial_solid_fraction", r.initial_solid_fraction},
                      {"mass_scaling_d_mm", r.mass_scaling_d_mm},
                      {"boundary", std::string(dem::to_string(r.boundary))}};
  if (r.e0) j["e0"] = *r.e0;
  if (r.relative_density) j["relative_density"] = *r.relative_density;
  if (r.state_parameter) j["state_parameter"] = *r.state_parameter;
  return j;
}

#undef GRAINLAB_GET

}  // namespace grainlab::schema
