#include "packing/text_packing.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "core/output_dir.hpp"

namespace grainlab::packing {

Expected<void> write_text_packing(const dem::World& world, const std::filesystem::path& path) {
  if (std::filesystem::exists(path))
    return make_error("'{}' already exists: grainlab never overwrites results", path.string());
  const auto& p = world.particles();
  const auto& b = world.walls();
  std::vector<std::size_t> slot(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) slot[p.id[k]] = k;
  std::string out;
  if (world.periodic()) {
    // The cell's bounding box for readers of the box line, and the cell itself: centres lie in
    // {h·s : s ∈ [0, 1)³} (wrapped at the last neighbour rebuild).
    const Mat3& h = world.cell().h;
    out = fmt::format("# box 0 0 0 {:.17g} {:.17g} {:.17g}\n", h(0, 0), h(1, 1), h(2, 2));
    out += fmt::format("# periodic cell h (rows) {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n",
                       h(0, 0), h(0, 1), h(0, 2), h(1, 0), h(1, 1), h(1, 2), h(2, 0), h(2, 1), h(2, 2));
  } else {
    out = fmt::format("# box {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", b.lo.x, b.lo.y, b.lo.z, b.hi.x,
                      b.hi.y, b.hi.z);
  }
  out += "# x_m y_m z_m r_m (grainlab text packing)\n";
  for (std::size_t id = 0; id < p.size(); ++id) {
    const std::size_t k = slot[id];
    out += fmt::format("{:.17g} {:.17g} {:.17g} {:.17g}\n", p.x[k].x, p.x[k].y, p.x[k].z, p.r[k]);
  }
  return write_text_file_atomic(path, out);
}

namespace {

// The largest sphere–sphere and sphere–wall overlaps, on a cell grid (cells of the largest
// diameter: only neighbouring cells can touch).
Expected<void> check_packing(const TextPacking& tp, const std::filesystem::path& path, const PackingChecks& c) {
  const std::size_t n = tp.centres.size();
  if (n < c.min_spheres)
    return make_error("{}: {} spheres: expected at least {} for a specimen", path.string(), n, c.min_spheres);
  const Vec3 lo = tp.box.lo, hi = tp.box.hi;
  if (!(hi.x > lo.x && hi.y > lo.y && hi.z > lo.z))
    return make_error("{}: the box header has max ≤ min on an axis: expected xmin < xmax, ymin < ymax, zmin < zmax",
                      path.string());
  double r_max = 0;
  for (double r : tp.radii) r_max = std::max(r_max, r);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = tp.centres[i];
    const double r = tp.radii[i], tol = c.max_overlap * r;
    const double reach[6] = {lo.x - (x.x - r), (x.x + r) - hi.x, lo.y - (x.y - r),
                             (x.y + r) - hi.y, lo.z - (x.z - r), (x.z + r) - hi.z};
    for (double d : reach)
      if (d > tol)
        return make_error("{}: sphere {} (x y z r = {:g} {:g} {:g} {:g}) reaches {:.3g} of its radius beyond the box "
                          "(at most {:g} accepted): is the box, or the unit (m), that of the packing?",
                          path.string(), i + 1, x.x, x.y, x.z, r, d / r, c.max_overlap);
  }
  const double cell = 2 * r_max;
  auto key = [&](const Vec3& x) {
    const auto ix = static_cast<std::int64_t>(std::floor((x.x - lo.x) / cell));
    const auto iy = static_cast<std::int64_t>(std::floor((x.y - lo.y) / cell));
    const auto iz = static_cast<std::int64_t>(std::floor((x.z - lo.z) / cell));
    return std::array<std::int64_t, 3>{ix, iy, iz};
  };
  std::map<std::array<std::int64_t, 3>, std::vector<std::size_t>> cells;
  for (std::size_t i = 0; i < n; ++i) cells[key(tp.centres[i])].push_back(i);
  double worst = 0;
  std::size_t wi = 0, wj = 0, count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = key(tp.centres[i]);
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = cells.find({k[0] + dx, k[1] + dy, k[2] + dz});
          if (it == cells.end()) continue;
          for (std::size_t j : it->second) {
            if (j <= i) continue;
            const Vec3 d = tp.centres[j] - tp.centres[i];
            const double dist = std::sqrt(dot(d, d));
            const double overlap = (tp.radii[i] + tp.radii[j] - dist) / std::min(tp.radii[i], tp.radii[j]);
            if (overlap > c.max_overlap) ++count;
            if (overlap > worst) worst = overlap, wi = i, wj = j;
          }
        }
  }
  if (worst > c.max_overlap)
    return make_error("{}: {} pairs of spheres overlap by more than {:g} of the smaller radius (the worst: spheres {} "
                      "and {}, {:.3g}): were diameters written as radii?",
                      path.string(), count, c.max_overlap, wi + 1, wj + 1, worst);
  return {};
}

}  // namespace

Expected<TextPacking> read_text_packing(const std::filesystem::path& path, const PackingChecks& checks) {
  std::ifstream in(path);
  if (!in) return make_error("cannot open packing '{}'", path.string());
  TextPacking tp;
  std::string line;
  int lineno = 0;
  bool have_box = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    std::istringstream ss(line);
    if (line[0] == '#') {
      std::string hash, word;
      ss >> hash >> word;
      if (word == "box") {
        if (!(ss >> tp.box.lo.x >> tp.box.lo.y >> tp.box.lo.z >> tp.box.hi.x >> tp.box.hi.y >> tp.box.hi.z))
          return make_error("{}:{}: expected '# box xmin ymin zmin xmax ymax zmax' (6 numbers, m)",
                            path.string(), lineno);
        have_box = true;
      }
      continue;
    }
    Vec3 x;
    double r = 0;
    std::string extra;
    if (!(ss >> x.x >> x.y >> x.z >> r) || (ss >> extra))
      return make_error("{}:{}: expected 4 numbers 'x y z r' (m)", path.string(), lineno);
    if (!(r > 0) || !is_finite(x)) return make_error("{}:{}: radius must be > 0 and coordinates finite", path.string(), lineno);
    tp.centres.push_back(x);
    tp.radii.push_back(r);
  }
  if (!have_box) return make_error("{}: missing the '# box xmin ymin zmin xmax ymax zmax' header line", path.string());
  if (tp.centres.empty()) return make_error("{}: no spheres", path.string());
  if (auto r = check_packing(tp, path, checks); !r) return r.error();
  return tp;
}

}  // namespace grainlab::packing
