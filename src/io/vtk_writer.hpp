#pragma once
// ParaView-readable snapshots in VTK's XML formats (ASCII, no VTK library):
//   <stem>_spheres.vtp   one point per sphere: radius [m], id, velocity [m/s], force [N]
//                        (glyph with "Sphere" scaled by radius in ParaView);
//   <stem>_walls.vtp     the six walls of the box as quads, with the normal force on each [N];
//   <stem>_contacts.vtp  (optional) the contact force network: a line between the centres of
//                        each touching pair, with the normal force magnitude [N] and force vector.
// A .pvd collection file lists the snapshots of a test by axial strain (write_pvd).
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/expected.hpp"
#include "dem/world.hpp"

namespace grainlab::io {

struct SnapshotFiles {
  std::vector<std::string> files;  ///< names written (relative to the folder)
};

/// Writes the snapshot files of `world` into `dir` with names starting with `stem`; never
/// overwrites (an existing file is an error).
Expected<SnapshotFiles> write_snapshot(const dem::World& world, const std::filesystem::path& dir,
                                       const std::string& stem, bool contacts);

/// The VTP text of the spheres, the walls and the contact network (for tests).
std::string spheres_vtp(const dem::World& world);
std::string walls_vtp(const dem::World& world);
std::string contacts_vtp(const dem::World& world);

/// A ParaView collection: (time value, file) pairs, written atomically (replaces an older one).
Expected<void> write_pvd(const std::filesystem::path& path,
                         const std::vector<std::pair<double, std::string>>& entries);

}  // namespace grainlab::io
