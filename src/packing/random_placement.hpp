#pragma once
// Random placement of spheres without overlap in a box (random sequential addition), seeded.
// Spheres are inserted largest first, each at uniformly random positions until it fits; a cell
// grid makes each trial O(1), so 18 000 spheres at a solid fraction of 0.3 take well under a
// second. This is the first step of the study's preparation (SPEC §6).
#include <cstdint>
#include <span>
#include <vector>

#include "core/expected.hpp"
#include "core/vec3.hpp"
#include "dem/wall_box.hpp"

namespace grainlab::packing {

struct PlacementDef {
  std::uint64_t seed = 1;        ///< random seed
  int max_trials_per_sphere = 200000;  ///< give up (error) after this many misses for one sphere
};

/// Centres for spheres of the given radii (in the given order), inside `box` and not touching
/// its walls or each other. Fails, saying which sphere, if the box is too full.
Expected<std::vector<Vec3>> place_randomly(std::span<const double> radii, const dem::WallBox& box,
                                           const PlacementDef& def);

}  // namespace grainlab::packing
