#pragma once
// Averages over a spherical region inside the specimen (PFC's "measurement sphere").
//
// Why: the wall stress and the box void ratio (SPEC §6) include the looser, weaker layers next to
// the rigid walls. In a box of 10–20 grains those layers are a sizeable share of the volume, so a
// critical-state stress ratio from the walls is that of the specimen *with* its boundary. The
// same quantities over a sphere one d_max clear of every wall describe the interior alone, which
// is what periodic-cell studies report.
#include <cstddef>

#include "core/vec3.hpp"

namespace grainlab::dem {

class World;

struct SphereRegion {
  Vec3 centre;
  double radius = 0;  ///< [m]; 0 = no region
};

/// The central measurement sphere of the current box: centred in it, radius half the smallest
/// side minus the largest sphere diameter (radius 0 when the box is too small for one). It
/// follows the walls, so during a test it shrinks with the shortest side.
SphereRegion central_sphere_region(const World& w);

struct RegionMeasures {
  double solid_fraction = 0;  ///< exact sphere–region intersection volumes / region volume
  double void_ratio = 0;
  /// Average stress (compression positive) [Pa], particle-based as PFC's measurement sphere:
  /// σ = (φ / Σ_{p∈S} V_p) Σ_{p∈S} Σ_{c∈p} F_c ⊗ (x_c − x_p) with S the spheres whose centres
  /// lie in the region, F_c the force p exerts at contact c (on a sphere or a wall) and φ the
  /// region's solid fraction, so that Σ V_p / φ is the volume those spheres stand for. For a
  /// sub-volume of a uniformly stressed packing it is that stress.
  Mat3 stress;
  std::size_t spheres = 0;  ///< |S|
};
RegionMeasures measure_in_sphere(const World& w, const SphereRegion& region);

}  // namespace grainlab::dem
