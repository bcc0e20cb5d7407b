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

/// Reads a text packing; errors name the file and line.
Expected<TextPacking> read_text_packing(const std::filesystem::path& path);

}  // namespace grainlab::packing
