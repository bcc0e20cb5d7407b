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

bool periodic_widths_suffice(const PeriodicCell& cell, double r_max, double skin) {
  return cell.min_width() >= 2.0 * (2.0 * r_max + skin);
}

void find_pairs_periodic(std::span<const Vec3> x, std::span<const double> r, double skin, const Mat3& h,
                         int threads, std::vector<PairKey>& keys, std::vector<PairImage>& images) {
  keys.clear();
  images.clear();
  const std::size_t n = x.size();
  if (n < 2) return;
  const double r_max = *std::max_element(r.begin(), r.end());
  const Mat3 h_inv = inverse(h);
  PeriodicCell cell;
  cell.h = h;
  double margin[3];  // a pair closer than 2·r_max + skin differs by less than this in s_a
  for (int a = 0; a < 3; ++a) margin[a] = (2.0 * r_max + skin) / cell.width(a);
  // The spheres, then their ghosts (owner and image).
  std::vector<Vec3> xs(x.begin(), x.end());
  std::vector<double> rs(r.begin(), r.end());
  std::vector<std::uint32_t> owner;
  std::vector<PairImage> ghost_image;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 s = h_inv * x[k];
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = s[a] > 1.0 - margin[a] ? -1 : 0;  // a ghost one cell back: near the far face
      hi[a] = s[a] < margin[a] ? 1 : 0;         // one cell on: near the near face
    }
    for (int nz = lo[2]; nz <= hi[2]; ++nz)
      for (int ny = lo[1]; ny <= hi[1]; ++ny)
        for (int nx = lo[0]; nx <= hi[0]; ++nx) {
          if (nx == 0 && ny == 0 && nz == 0) continue;
          PairImage im;
          im.n[0] = static_cast<std::int8_t>(nx);
          im.n[1] = static_cast<std::int8_t>(ny);
          im.n[2] = static_cast<std::int8_t>(nz);
          xs.push_back(x[k] + h * Vec3{static_cast<double>(nx), static_cast<double>(ny), static_cast<double>(nz)});
          rs.push_back(r[k]);
          owner.push_back(static_cast<std::uint32_t>(k));
          ghost_image.push_back(im);
        }
  }
  std::vector<PairKey> found;
  find_pairs_multilevel(xs, rs, skin, threads, found);
  // Map to sphere pairs; a pair across a face is found from both sides (i with j's ghost, j
  // with i's ghost at the opposite image), so equal entries are dropped after the sort.
  std::vector<std::pair<PairKey, std::uint32_t>> mapped;
  mapped.reserve(found.size());
  auto pack = [](const PairImage& im) {
    return static_cast<std::uint32_t>(static_cast<std::uint8_t>(im.n[0])) |
           static_cast<std::uint32_t>(static_cast<std::uint8_t>(im.n[1])) << 8 |
           static_cast<std::uint32_t>(static_cast<std::uint8_t>(im.n[2])) << 16;
  };
  for (const PairKey key : found) {
    const std::uint32_t a = key_i(key), b = key_j(key);  // a < b
    if (a >= n) continue;                               // two ghosts: found between spheres too
    if (b < n) {
      mapped.push_back({key, 0});
      continue;
    }
    const std::uint32_t j = owner[b - n];
    PairImage im = ghost_image[b - n];
    if (j == a) continue;  // a sphere and its own image: impossible in a wide enough cell
    if (j < a) {
      for (auto& c : im.n) c = static_cast<std::int8_t>(-c);
      mapped.push_back({make_pair_key(j, a), pack(im)});
    } else {
      mapped.push_back({make_pair_key(a, j), pack(im)});
    }
  }
  std::sort(mapped.begin(), mapped.end());
  mapped.erase(std::unique(mapped.begin(), mapped.end()), mapped.end());
  keys.reserve(mapped.size());
  images.reserve(mapped.size());
  for (const auto& [key, packed] : mapped) {
    keys.push_back(key);
    PairImage im;
    for (int a = 0; a < 3; ++a) im.n[a] = static_cast<std::int8_t>((packed >> (8 * a)) & 0xffu);
    images.push_back(im);
  }
}

void find_pairs_periodic_brute_force(std::span<const Vec3> x, std::span<const double> r, double skin,
                                     const Mat3& h, std::vector<PairKey>& keys, std::vector<PairImage>& images) {
  keys.clear();
  images.clear();
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      const double reach = r[i] + r[j] + skin;
      for (int nz = -1; nz <= 1; ++nz)
        for (int ny = -1; ny <= 1; ++ny)
          for (int nx = -1; nx <= 1; ++nx) {
            const Vec3 shift = h * Vec3{static_cast<double>(nx), static_cast<double>(ny), static_cast<double>(nz)};
            if (norm2(x[j] + shift - x[i]) < reach * reach) {
              keys.push_back(make_pair_key(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)));
              PairImage im;
              im.n[0] = static_cast<std::int8_t>(nx);
              im.n[1] = static_cast<std::int8_t>(ny);
              im.n[2] = static_cast<std::int8_t>(nz);
              images.push_back(im);
            }
          }
    }
}

}  // namespace grainlab::dem
