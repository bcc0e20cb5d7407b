#pragma once
// Plain-text sphere packings, so that other codes can run grainlab's packings and grainlab
// theirs. Format (SI units):
//   # box xmin ymin zmin xmax ymax zmax
//   x y z r            (one sphere per line; further lines starting with # are comments)
#include <filesystem>
#include <vector>

#include "core/expected.hpp"
#include "dem/wall_box.hpp"
#include "dem/world.hpp"

namespace grainlab::packing {

struct TextPacking {
  dem::WallBox box;
  std::vector<Vec3> centres;   ///< [m]
  std::vector<double> radii;   ///< [m]
};

/// Writes the world's spheres (in original id order) and its box; never overwrites.
Expected<void> write_text_packing(const dem::World& world, const std::filesystem::path& path);

/// What an imported packing must satisfy before a test runs on it: a packing that breaks these
/// was written wrongly (diameters as radii, millimetres as metres, another file's box), and a
/// test on it would give numbers with no meaning.
struct PackingChecks {
  /// Largest overlap of two spheres (or of a sphere and a wall) as a fraction of the smaller
  /// radius. A packing consolidated at 400 kPa with the study's glass overlaps by ≈ 1e-5 of a
  /// radius; diameters written as radii give ≈ 1.
  double max_overlap = 0.05;
  std::size_t min_spheres = 10;  ///< fewer cannot make a specimen
};

/// Reads a text packing and checks it (`checks`); errors name the file and line, or the spheres
/// and the overlap that break a check.
Expected<TextPacking> read_text_packing(const std::filesystem::path& path, const PackingChecks& checks = {});

}  // namespace grainlab::packing
