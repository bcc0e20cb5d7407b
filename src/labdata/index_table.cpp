#include "labdata/index_table.hpp"

#include "labdata/table.hpp"

namespace grainlab::labdata {

Expected<std::vector<IndexRow>> read_index_table(const std::filesystem::path& path) {
  auto text = read_text(path);
  if (!text) return text.error();
  auto rows = split_rows(*text, path.string());
  if (!rows) return rows.error();
  if (rows->empty()) return make_error("{}: empty file", path.string());
  Table t;
  t.file = path.string();
  t.header = rows->front();
  t.rows.assign(rows->begin() + 1, rows->end());
  auto cu = t.require("cu", "coefficient of uniformity");
  if (!cu) return cu.error();
  const auto mat = t.find("material");
  const auto e0 = t.find("e0"), emax = t.find("e_max"), emin = t.find("e_min"), dr = t.find("dr_percent");
  if (!e0 && !emax && !emin && !dr)
    return make_error("{}:{}: no data column: expected any of e0, e_max, e_min, dr_percent", t.file, t.header.line);
  std::vector<IndexRow> out;
  for (const Row& r : t.rows) {
    IndexRow x;
    x.line = r.line;
    if (mat && *mat < r.fields.size()) x.material = r.fields[*mat];
    auto get = [&](std::optional<std::size_t> c, double scale, double& v) -> Expected<void> {
      if (!c || *c >= r.fields.size() || r.fields[*c].empty()) return {};
      auto n = parse_number(t, r, *c);
      if (!n) return n.error();
      v = *n * scale;
      return {};
    };
    if (*cu >= r.fields.size() || r.fields[*cu].empty())
      return make_error("{}:{}: column {} ('{}') is empty", t.file, r.line, *cu + 1, printable(t.header.fields[*cu]));
    for (auto res : {get(std::optional<std::size_t>(*cu), 1, x.cu), get(e0, 1, x.e0), get(emax, 1, x.e_max), get(emin, 1, x.e_min),
                     get(dr, 0.01, x.dr)})
      if (!res) return res.error();
    out.push_back(x);
  }
  return out;
}

}  // namespace grainlab::labdata
