#pragma once
// Candidate pairs for the Verlet list: all (i, j), i < j, whose surfaces are closer than `skin`:
// |x_i − x_j| < r_i + r_j + skin. Output is sorted by (i, j), so contact order (and every sum
// over contacts) is independent of the search structure and of the thread count.
//
// find_pairs_multilevel: a multi-level cell grid (after Ogarko & Luding 2012, MercuryDPM's HGrid).
// Particles are put in levels by radius, a factor 2 apart; level L has cells of size
// ≥ 2·r_max(L) + skin. A particle searches the 27 cells around it in its own level and in every
// coarser level, so each pair is found from its smaller member. A single grid sized for the
// largest sphere would put O((r_max/r_min)³) small spheres in each cell; with levels the work
// per sphere stays O(27 · levels) whatever the grading.
// find_pairs_brute_force: the O(N²) oracle used by tests.
#include <cstdint>
#include <span>
#include <vector>

#include "core/vec3.hpp"
#include "dem/periodic_cell.hpp"

namespace grainlab::dem {

/// A pair key: (i << 32) | j with i < j; sorting keys sorts pairs by (i, j).
using PairKey = std::uint64_t;
constexpr PairKey make_pair_key(std::uint32_t i, std::uint32_t j) {
  return (static_cast<PairKey>(i) << 32) | j;
}
constexpr std::uint32_t key_i(PairKey k) { return static_cast<std::uint32_t>(k >> 32); }
constexpr std::uint32_t key_j(PairKey k) { return static_cast<std::uint32_t>(k & 0xffffffffu); }

void find_pairs_multilevel(std::span<const Vec3> x, std::span<const double> r, double skin,
                           int threads, std::vector<PairKey>& out);

void find_pairs_brute_force(std::span<const Vec3> x, std::span<const double> r, double skin,
                            std::vector<PairKey>& out);

/// Candidate pairs in the periodic cell h: every (i, j), i < j, with an image n such that
/// |x_j + h·n − x_i| < r_i + r_j + skin, sorted by (i, j), `images[q]` the image of pair q. The
/// positions lie in the cell (reduced coordinates in [0, 1]). A pair has one image at most when
/// every width of the cell is at least 2·(2·r_max + skin), which the caller checks
/// (periodic_widths_suffice). The search runs find_pairs_multilevel on the spheres and their
/// ghosts: the copies x + h·n of those within 2·r_max + skin of a face.
void find_pairs_periodic(std::span<const Vec3> x, std::span<const double> r, double skin, const Mat3& h,
                         int threads, std::vector<PairKey>& keys, std::vector<PairImage>& images);

/// O(N²·27) oracle of find_pairs_periodic.
void find_pairs_periodic_brute_force(std::span<const Vec3> x, std::span<const double> r, double skin,
                                     const Mat3& h, std::vector<PairKey>& keys, std::vector<PairImage>& images);

/// Whether the cell is wide enough for one image per pair: min width ≥ 2·(2·r_max + skin).
bool periodic_widths_suffice(const PeriodicCell& cell, double r_max, double skin);

/// Number of grid levels find_pairs_multilevel uses for these radii.
int multilevel_level_count(std::span<const double> r);

}  // namespace grainlab::dem
