#pragma once
// grainlab::schema — how a built specimen is made: one reader for a study's [specimens.NAME]
// table and grainlab prepare's [specimen] table, with the defaults here only
// (docs/specimens.md §8):
//
//   spheres = 2429                        number of spheres
//   seed = 1                              placement and sampling seed
//   e0 | relative_density | state_parameter   the state at p0′ (at most one; D_r against the
//                                         grading's index void ratios, ψ against its CSL)
//   method = "friction" | "study" | "growth"  friction-adjusted (the default with a state), the
//                                         study's e_pre method, or one radius growth (the default
//                                         without a state: e0 is what it is)
//   e_tolerance = 0.003                   |e0 − target| accepted
//   box_mm = 0                            cube side (> 0: the sizes scaled to fill it); 0 = the
//                                         grading's sizes, the box follows from e0
//   prep_friction = -1                    growth: friction during the radius growth (< 0: μ)
//   prep_friction_max = -1                friction method: the largest friction searched (< 0: μ)
//   initial_solid_fraction = 0.30         random placement before the growth
//   mass_scaling_d_mm = 0                 spheres finer than this get its mass (0 = off)
//   boundary = "walls" | "periodic"       the wall box or a periodic cell
//
// Renamed prepare keys (refused with the new name): preparation.e_tolerance →
// specimen.e_tolerance, preparation.friction_max → specimen.prep_friction_max,
// preparation.placement_solid_fraction → specimen.initial_solid_fraction,
// numerics.mass_scaling_d_mm → specimen.mass_scaling_d_mm; specimen.sizing is gone (box_mm > 0
// is sizing by the box).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "config/config.hpp"
#include "core/expected.hpp"
#include "dem/world.hpp"

namespace grainlab::schema {

struct SpecimenRecipe {
  enum class Method { Friction, Study, Growth };
  std::size_t spheres = 2429;
  std::uint64_t seed = 1;
  std::optional<double> e0, relative_density, state_parameter;  ///< at most one
  Method method = Method::Growth;      ///< read: Friction when a state is given, else Growth
  double e_tolerance = 0.003;
  double box_mm = 0;
  double prep_friction = -1;
  double prep_friction_max = -1;
  double initial_solid_fraction = 0.30;
  double mass_scaling_d_mm = 0;
  dem::Boundary boundary = dem::Boundary::Walls;

  bool has_state() const { return e0 || relative_density || state_parameter; }
};

std::string_view to_string(SpecimenRecipe::Method m);  ///< "friction", "study", "growth"

/// Reads table `table` ("specimens.a", "specimen"): the keys above, each checked for its range,
/// and the combinations (one state; a growth aims at no D_r or ψ; friction and study need a
/// state). Errors name FILE:LINE and the key.
Expected<SpecimenRecipe> read_specimen_recipe(config::Config& c, const std::string& table);
/// The same with each key's default taken from `defaults` (a calibration's [drained.specimen]
/// over its [specimen], key by key). A state given in the table replaces the inherited one; the
/// method left out is the inherited one where both have a state, else as above.
Expected<SpecimenRecipe> read_specimen_recipe(config::Config& c, const std::string& table,
                                              const SpecimenRecipe& defaults);

/// The table's keys, every value written (a state that is not given is left out).
nlohmann::json specimen_recipe_json(const SpecimenRecipe& r);

}  // namespace grainlab::schema
