#include "dem/neighbor/pair_search.hpp"

#include <algorithm>
#include <cmath>

#include <omp.h>

namespace grainlab::dem {
namespace {

constexpr int max_levels = 16;

struct Grid {
  double cell[3];
  int n[3];
  std::vector<std::uint32_t> start;  // ncells + 1
  std::vector<std::uint32_t> items;  // particle indices, ascending within a cell
};

int level_of(double r, double r_min, int levels) {
  const int l = static_cast<int>(std::floor(std::log2(r / r_min)));
  return std::clamp(l, 0, levels - 1);
}

}  // namespace

int multilevel_level_count(std::span<const double> r) {
  if (r.empty()) return 1;
  const auto [mn, mx] = std::minmax_element(r.begin(), r.end());
  const int l = static_cast<int>(std::floor(std::log2(*mx / *mn))) + 1;
  return std::clamp(l, 1, max_levels);
}

void find_pairs_multilevel(std::span<const Vec3> x, std::span<const double> r, double skin,
                           int threads, std::vector<PairKey>& out) {
  out.clear();
  const std::size_t n = x.size();
  if (n < 2) return;
  const double r_min = *std::min_element(r.begin(), r.end());
  const int levels = multilevel_level_count(r);

  Vec3 lo = x[0], hi = x[0];
  for (const Vec3& p : x)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }

  std::vector<int> level(n);
  std::vector<double> level_rmax(levels, 0.0);
  std::vector<std::size_t> level_count(levels, 0);
  for (std::size_t k = 0; k < n; ++k) {
    level[k] = level_of(r[k], r_min, levels);
    level_rmax[level[k]] = std::max(level_rmax[level[k]], r[k]);
    ++level_count[level[k]];
  }

  std::vector<Grid> grids(levels);
  for (int L = 0; L < levels; ++L) {
    Grid& g = grids[L];
    const double min_cell = 2.0 * level_rmax[L] + skin;
    // Cap the cell count at a few per particle so that sparse clouds do not allocate huge grids.
    const double max_cells = std::max<double>(64.0, 8.0 * static_cast<double>(level_count[L]));
    double total = 1.0;
    for (int a = 0; a < 3; ++a) {
      const double ext = std::max(hi[a] - lo[a], 1e-300);
      g.n[a] = std::max(1, static_cast<int>(std::min(ext / std::max(min_cell, 1e-300), 1.0e6)));
      total *= g.n[a];
    }
    while (total > max_cells) {
      int amax = 0;
      for (int a = 1; a < 3; ++a)
        if (g.n[a] > g.n[amax]) amax = a;
      g.n[amax] = std::max(1, g.n[amax] / 2);
      total = static_cast<double>(g.n[0]) * g.n[1] * g.n[2];
    }
    for (int a = 0; a < 3; ++a) g.cell[a] = std::max(hi[a] - lo[a], 1e-300) / g.n[a];
    g.start.assign(static_cast<std::size_t>(g.n[0]) * g.n[1] * g.n[2] + 1, 0);
  }

  auto cell_coord = [&](const Grid& g, const Vec3& p, int a) {
    return std::clamp(static_cast<int>((p[a] - lo[a]) / g.cell[a]), 0, g.n[a] - 1);
  };
  auto cell_index = [&](const Grid& g, int cx, int cy, int cz) {
    return (static_cast<std::size_t>(cz) * g.n[1] + cy) * g.n[0] + cx;
  };

  // Counting sort of particles into the cells of their level (ascending index within a cell).
  std::vector<std::size_t> cell_of(n);
  for (std::size_t k = 0; k < n; ++k) {
    Grid& g = grids[level[k]];
    cell_of[k] = cell_index(g, cell_coord(g, x[k], 0), cell_coord(g, x[k], 1), cell_coord(g, x[k], 2));
    ++g.start[cell_of[k] + 1];
  }
  for (Grid& g : grids) {
    for (std::size_t c = 1; c < g.start.size(); ++c) g.start[c] += g.start[c - 1];
    g.items.resize(g.start.back());
  }
  {
    std::vector<std::vector<std::uint32_t>> fill(levels);
    for (int L = 0; L < levels; ++L) fill[L].assign(grids[L].start.begin(), grids[L].start.end() - 1);
    for (std::size_t k = 0; k < n; ++k) {
      Grid& g = grids[level[k]];
      g.items[fill[level[k]][cell_of[k]]++] = static_cast<std::uint32_t>(k);
    }
  }

  const int nt = std::max(1, threads);
  std::vector<std::vector<PairKey>> local(nt);
#pragma omp parallel num_threads(nt)
  {
    std::vector<PairKey>& mine = local[omp_get_thread_num()];
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 xi = x[i];
      const double ri = r[i];
      for (int L = level[i]; L < levels; ++L) {
        const Grid& g = grids[L];
        const int cx = cell_coord(g, xi, 0), cy = cell_coord(g, xi, 1), cz = cell_coord(g, xi, 2);
        for (int z = std::max(cz - 1, 0); z <= std::min(cz + 1, g.n[2] - 1); ++z)
          for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, g.n[1] - 1); ++y)
            for (int xx = std::max(cx - 1, 0); xx <= std::min(cx + 1, g.n[0] - 1); ++xx) {
              const std::size_t c = cell_index(g, xx, y, z);
              for (std::uint32_t q = g.start[c]; q < g.start[c + 1]; ++q) {
                const std::uint32_t j = g.items[q];
                if (L == level[i] && j <= i) continue;  // same level: found from the lower index
                const double reach = ri + r[j] + skin;
                if (norm2(x[j] - xi) < reach * reach) {
                  const auto a = static_cast<std::uint32_t>(i);
                  mine.push_back(a < j ? make_pair_key(a, j) : make_pair_key(j, a));
                }
              }
            }
      }
    }
  }
  std::size_t total = 0;
  for (const auto& v : local) total += v.size();
  out.reserve(total);
  for (const auto& v : local) out.insert(out.end(), v.begin(), v.end());
  std::sort(out.begin(), out.end());
}

void find_pairs_brute_force(std::span<const Vec3> x, std::span<const double> r, double skin,
                            std::vector<PairKey>& out) {
  out.clear();
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      const double reach = r[i] + r[j] + skin;
      if (norm2(x[j] - x[i]) < reach * reach)
        out.push_back(make_pair_key(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)));
    }
}

}  // namespace grainlab::dem
