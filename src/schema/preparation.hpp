#pragma once
// grainlab::schema — the search knobs of a specimen preparation (grainlab prepare's
// [preparation] table; docs/specimens.md), read into packing::SpecimenDef. The defaults are the
// struct's own (packing/specimen.hpp), so they live in one place:
//
//   max_iterations, expansion_rate, relax_unbalanced, relax_max_steps, check_every,
//   first_pre_offset                         the study's method (e_pre search)
//   friction_loose_offset, growth_max_rate, growth_relaxation, growth_inertial_number,
//   prep_unbalanced, prep_max_steps, creep_max_steps, arrest_offset, friction_first_guess,
//   friction_prior_slope                     the friction-adjusted method
#include <string>

#include <nlohmann/json.hpp>

#include "config/config.hpp"
#include "core/expected.hpp"
#include "packing/specimen.hpp"

namespace grainlab::schema {

/// Reads table `table` ("preparation") into `d`: each key's default is d's value, each value is
/// checked for its range; errors name FILE:LINE and the key.
Expected<void> read_preparation(config::Config& c, const std::string& table, packing::SpecimenDef& d);

/// The table's keys with d's values.
nlohmann::json preparation_json(const packing::SpecimenDef& d);

}  // namespace grainlab::schema
