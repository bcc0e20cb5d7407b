#include "packing/random_placement.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/rng.hpp"

namespace grainlab::packing {

Expected<std::vector<Vec3>> place_randomly(std::span<const double> radii, const dem::WallBox& box,
                                           const PlacementDef& def) {
  const std::size_t n = radii.size();
  std::vector<Vec3> out(n);
  if (n == 0) return out;
  const double r_max = *std::max_element(radii.begin(), radii.end());
  for (int a = 0; a < 3; ++a)
    if (box.length(a) <= 2 * r_max)
      return make_error("box length {} m on axis {} is smaller than the largest diameter {} m",
                        box.length(a), "xyz"[a], 2 * r_max);
  // Grid of cells of size >= 2 r_max: a sphere overlaps only spheres in the 27 cells around it.
  int dims[3];
  double cell[3];
  for (int a = 0; a < 3; ++a) {
    dims[a] = std::max(1, static_cast<int>(box.length(a) / (2 * r_max)));
    cell[a] = box.length(a) / dims[a];
  }
  std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2]);
  auto coord = [&](const Vec3& x, int a) {
    return std::clamp(static_cast<int>((x[a] - box.lo[a]) / cell[a]), 0, dims[a] - 1);
  };
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return radii[a] > radii[b]; });
  Rng rng(def.seed);
  for (std::uint32_t k : order) {
    const double r = radii[k];
    bool placed = false;
    for (int trial = 0; trial < def.max_trials_per_sphere && !placed; ++trial) {
      Vec3 x;
      for (int a = 0; a < 3; ++a) x[a] = rng.uniform(box.lo[a] + r, box.hi[a] - r);
      const int cx = coord(x, 0), cy = coord(x, 1), cz = coord(x, 2);
      bool free = true;
      for (int z = std::max(cz - 1, 0); free && z <= std::min(cz + 1, dims[2] - 1); ++z)
        for (int y = std::max(cy - 1, 0); free && y <= std::min(cy + 1, dims[1] - 1); ++y)
          for (int xx = std::max(cx - 1, 0); free && xx <= std::min(cx + 1, dims[0] - 1); ++xx)
            for (std::uint32_t o : cells[(static_cast<std::size_t>(z) * dims[1] + y) * dims[0] + xx]) {
              const double s = r + radii[o];
              if (norm2(out[o] - x) < s * s) {
                free = false;
                break;
              }
            }
      if (!free) continue;
      out[k] = x;
      cells[(static_cast<std::size_t>(cz) * dims[1] + cy) * dims[0] + cx].push_back(k);
      placed = true;
    }
    if (!placed)
      return make_error("random placement failed for sphere {} (radius {} m) after {} trials: the "
                        "box is too full for placement without overlap; use a larger box or "
                        "smaller initial radii", k, r, def.max_trials_per_sphere);
  }
  return out;
}

}  // namespace grainlab::packing
