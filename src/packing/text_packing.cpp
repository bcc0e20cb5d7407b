#include "packing/text_packing.hpp"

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
  std::string out = fmt::format("# box {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", b.lo.x, b.lo.y,
                                b.lo.z, b.hi.x, b.hi.y, b.hi.z);
  out += "# x_m y_m z_m r_m (grainlab text packing)\n";
  for (std::size_t id = 0; id < p.size(); ++id) {
    const std::size_t k = slot[id];
    out += fmt::format("{:.17g} {:.17g} {:.17g} {:.17g}\n", p.x[k].x, p.x[k].y, p.x[k].z, p.r[k]);
  }
  return write_text_file_atomic(path, out);
}

Expected<TextPacking> read_text_packing(const std::filesystem::path& path) {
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
  return tp;
}

}  // namespace grainlab::packing
