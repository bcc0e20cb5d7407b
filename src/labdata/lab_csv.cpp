#include "labdata/lab_csv.hpp"

#include <algorithm>
#include <cmath>

#include <toml++/toml.h>

namespace grainlab::labdata {
using analysis::Loading;
using analysis::nan;
using analysis::TestCurve;

void rezero_strain(std::vector<double>& eps) {
  if (eps.empty()) return;
  const double e0 = eps.front();
  if (e0 == 0) return;
  for (double& e : eps) e = (e - e0) / (1.0 - e0);
}

Expected<void> check_row_widths(const Table& t) {
  const std::size_t w = t.header.fields.size();
  for (const Row& r : t.rows)
    for (std::size_t k = w; k < r.fields.size(); ++k)
      if (!r.fields[k].empty())
        return make_error("{}:{}: {} fields, but the header (line {}) has {} columns", t.file, r.line, r.fields.size(),
                          t.header.line, w);
  return {};
}

Expected<void> apply_mapping(ColumnMap& m, std::string_view kv) {
  const std::size_t eq = kv.find('=');
  if (eq == std::string_view::npos) return make_error("mapping '{}': expected key=value", printable(kv));
  const std::string k = trim(kv.substr(0, eq)), v = trim(kv.substr(eq + 1));
  auto num = [&](double scale, double& out) -> Expected<void> {
    try {
      std::size_t used = 0;
      out = std::stod(v, &used) * scale;
      if (used != v.size() || !std::isfinite(out)) throw std::invalid_argument("");
    } catch (...) {
      return make_error("mapping key '{}': expected a number, got '{}'", k, printable(v));
    }
    return {};
  };
  std::string* s = nullptr;
  if (k == "eps_a") s = &m.eps_a;
  else if (k == "q") s = &m.q;
  else if (k == "p") s = &m.p;
  else if (k == "u") s = &m.u;
  else if (k == "du") s = &m.du;
  else if (k == "eps_v") s = &m.eps_v;
  else if (k == "cell") s = &m.cell;
  else if (k == "e") s = &m.e;
  else if (k == "load") s = &m.load;
  else if (k == "disp") s = &m.disp;
  else if (k == "vol") s = &m.vol;
  else if (k == "strain_unit") s = &m.strain_unit;
  else if (k == "stress_unit") s = &m.stress_unit;
  else if (k == "force_unit") s = &m.force_unit;
  else if (k == "length_unit") s = &m.length_unit;
  else if (k == "volume_unit") s = &m.volume_unit;
  if (s) {
    const Quantity unit_kind[] = {Quantity::Strain, Quantity::Stress, Quantity::Force, Quantity::Length,
                                  Quantity::Volume};
    const std::string* unit_keys[] = {&m.strain_unit, &m.stress_unit, &m.force_unit, &m.length_unit, &m.volume_unit};
    for (int i = 0; i < 5; ++i)
      if (s == unit_keys[i] && !v.empty())
        if (auto f = unit_factor(v, unit_kind[i]); !f) return make_error("mapping key '{}': {}", k, f.error().message);
    *s = v;
    return {};
  }
  if (k == "h0_mm") return num(1e-3, m.h0);
  if (k == "d0_mm") return num(1e-3, m.d0);
  if (k == "p0_kPa") return num(1e3, m.p0);
  if (k == "e0") return num(1, m.e0);
  if (k == "cu") return num(1, m.cu);
  if (k == "raw") {
    if (v != "true" && v != "false")
      return make_error("mapping key 'raw': expected true or false, got '{}'", printable(v));
    m.raw = v == "true";
    return {};
  }
  if (k == "zero_load") {
    if (v != "true" && v != "false")
      return make_error("mapping key 'zero_load': expected true or false, got '{}'", printable(v));
    m.zero_load = v == "true";
    return {};
  }
  if (k == "loading") {
    m.loading = analysis::loading_from_string(v);
    if (m.loading == Loading::Unknown)
      return make_error("mapping key 'loading': expected CIDC or CIUC, got '{}'", printable(v));
    return {};
  }
  if (k == "delimiter") {
    if (v == "tab" || v == "\\t") m.delimiter = '\t';
    else if (v.size() == 1) m.delimiter = v[0];
    else return make_error("mapping key 'delimiter': expected one character or 'tab', got '{}'", printable(v));
    return {};
  }
  return make_error("unknown mapping key '{}' (see docs/analysis.md, 'Lab files')", printable(k));
}

Expected<ColumnMap> read_mapping_file(const std::filesystem::path& path) {
  auto text = read_text(path);
  if (!text) return text.error();
  return parse_mapping_toml(*text, path.string());
}

Expected<ColumnMap> parse_mapping_toml(std::string_view text, const std::string& file) {
  const std::filesystem::path path(file);
  toml::table tbl;
  try {
    tbl = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    return make_error("{}:{}:{}: {}", path.string(), e.source().begin.line, e.source().begin.column,
                      std::string(e.description()));
  }
  ColumnMap m;
  Expected<void> status;
  auto visit = [&](const toml::table& t, auto& self, const std::string& prefix) -> Expected<void> {
    for (auto&& [key, node] : t) {
      const std::string k(key.str());
      if (auto* sub = node.as_table()) {
        if (prefix.empty() && (k == "columns" || k == "units" || k == "specimen")) {
          if (auto r = self(*sub, self, k); !r) return r;
          continue;
        }
        return make_error("{}:{}: unknown table '{}'", path.string(), node.source().begin.line, printable(k));
      }
      std::string v;
      if (auto s = node.template value<std::string>()) v = *s;
      else if (auto d = node.template value<double>()) v = fmt::format("{:.17g}", *d);
      else if (auto b = node.template value<bool>()) v = *b ? "true" : "false";
      else
        return make_error("{}:{}: key '{}': expected a string, number or boolean", path.string(),
                          node.source().begin.line, printable(k));
      if (auto r = apply_mapping(m, k + "=" + v); !r)
        return make_error("{}:{}: {}", path.string(), node.source().begin.line, r.error().message);
    }
    return {};
  };
  if (auto r = visit(tbl, visit, ""); !r) return r.error();
  return m;
}

Expected<TestCurve> curve_from_raw(const RawReadings& r) {
  const std::size_t n = r.load.size();
  if (!(r.h0 > 0) || !(r.d0 > 0))
    return make_error("raw readings need the specimen height and diameter at the start of shear (h0_mm, d0_mm)");
  if (n == 0) return make_error("raw readings: no rows");
  const double A0 = M_PI * r.d0 * r.d0 / 4.0, V0 = A0 * r.h0;
  TestCurve c;
  const double F0 = r.zero_load ? r.load[0] : 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double ea = (r.disp[i] - r.disp[0]) / r.h0;
    const double ev = r.vol.empty() ? 0.0 : (r.vol[i] - r.vol[0]) / V0;
    if (!(ea < 1.0)) return make_error("raw readings: axial displacement reaches the specimen height at reading {}", i + 1);
    const double A = A0 * (1.0 - ev) / (1.0 - ea);
    const double q = (r.load[i] - F0) / A;
    const double s3 = r.cell[i] - r.u[i];
    c.eps_a.push_back(ea);
    c.eps_v.push_back(ev);
    c.q.push_back(q);
    c.p.push_back(s3 + q / 3.0);
    c.du.push_back(r.u[i] - r.u[0]);
  }
  c.p0 = c.p.front();
  return c;
}

Expected<LabRead> parse_lab_csv(std::string_view text, const std::string& file, const ColumnMap& m) {
  auto rows = split_rows(text, file, m.delimiter);
  if (!rows) return rows.error();
  if (rows->empty()) return make_error("{}: no header row", file);
  Table t;
  t.file = file;
  t.header = rows->front();
  t.rows.assign(rows->begin() + 1, rows->end());
  if (auto w = check_row_widths(t); !w) return w.error();
  if (t.rows.empty()) return make_error("{}: the header (line {}) has no data rows below it", file, t.header.line);

  struct Want {
    const std::string* name;
    const char* role;
    Quantity q;
    const std::string* unit;
    const char* dflt;
    const char* key;  ///< the mapping key of `unit`
  };
  std::vector<Want> wants;
  if (m.raw) {
    if (m.load.empty() || m.disp.empty() || m.cell.empty() || m.u.empty())
      return make_error("{}: raw mode needs the columns load, disp, cell and u in the mapping", file);
    wants = {{&m.load, "axial load", Quantity::Force, &m.force_unit, "kN", "force_unit"},
             {&m.disp, "axial displacement", Quantity::Length, &m.length_unit, "mm", "length_unit"},
             {&m.cell, "cell pressure", Quantity::Stress, &m.stress_unit, "kPa", "stress_unit"},
             {&m.u, "pore pressure", Quantity::Stress, &m.stress_unit, "kPa", "stress_unit"}};
    if (!m.vol.empty())
      wants.push_back({&m.vol, "volume change", Quantity::Volume, &m.volume_unit, "mm3", "volume_unit"});
  } else {
    if (m.eps_a.empty() || m.q.empty())
      return make_error("{}: the mapping must name the axial strain (eps_a=…) and deviator stress (q=…) columns", file);
    wants = {{&m.eps_a, "axial strain", Quantity::Strain, &m.strain_unit, "%", "strain_unit"},
             {&m.q, "deviator stress", Quantity::Stress, &m.stress_unit, "kPa", "stress_unit"}};
    if (!m.p.empty()) wants.push_back({&m.p, "p'", Quantity::Stress, &m.stress_unit, "kPa", "stress_unit"});
    if (!m.u.empty()) wants.push_back({&m.u, "pore pressure", Quantity::Stress, &m.stress_unit, "kPa", "stress_unit"});
    if (!m.cell.empty())
      wants.push_back({&m.cell, "cell pressure", Quantity::Stress, &m.stress_unit, "kPa", "stress_unit"});
    if (!m.du.empty())
      wants.push_back({&m.du, "excess pore pressure", Quantity::Stress, &m.stress_unit, "kPa", "stress_unit"});
    if (!m.eps_v.empty())
      wants.push_back({&m.eps_v, "volumetric strain", Quantity::Strain, &m.strain_unit, "%", "strain_unit"});
    if (!m.e.empty()) wants.push_back({&m.e, "void ratio", Quantity::Strain, nullptr, "-", ""});
    if (m.p.empty() && (m.u.empty() || m.cell.empty()) && (m.du.empty() || !std::isfinite(m.p0)))
      return make_error("{}: p' cannot be formed: map p, or u and cell, or du together with p0_kPa", file);
  }
  std::vector<std::size_t> cols;
  std::vector<double> scale;
  std::vector<std::string> notes;
  static const std::string empty;
  for (const auto& w : wants) {
    auto c = t.require(*w.name, w.role);
    if (!c) return c.error();
    cols.push_back(*c);
    auto f = column_unit(t, *c, w.q, w.unit ? *w.unit : empty, w.key, w.dflt);
    if (!f) return f.error();
    scale.push_back(f->factor);
    if (!f->note.empty()) notes.push_back(f->note);
  }
  std::vector<const Row*> rp;
  for (const Row& r : t.rows) rp.push_back(&r);
  auto data = numeric_columns(t, cols, rp);
  if (!data) return data.error();
  for (std::size_t k = 0; k < cols.size(); ++k)
    for (double& v : data->values[k]) v *= scale[k];
  LabRead out;
  out.format = "csv";
  out.warnings = notes;
  out.warnings.insert(out.warnings.end(), data->gaps.begin(), data->gaps.end());
  if (data->lines.size() < 3) return make_error("{}: only {} complete data rows; at least 3 are needed", file, data->lines.size());
  TestCurve c;
  auto col = [&](const std::string& name) -> std::vector<double>* {
    for (std::size_t k = 0; k < wants.size(); ++k)
      if (wants[k].name == &name) return &data->values[k];
    return nullptr;
  };
  if (m.raw) {
    RawReadings r{*col(m.load), *col(m.disp), *col(m.cell), *col(m.u), m.vol.empty() ? std::vector<double>{} : *col(m.vol),
                  m.h0, m.d0, m.zero_load};
    auto cr = curve_from_raw(r);
    if (!cr) return make_error("{}: {}", file, cr.error().message);
    c = std::move(*cr);
  } else {
    c.eps_a = *col(m.eps_a);
    c.q = *col(m.q);
    if (auto* v = col(m.eps_v)) c.eps_v = *v;
    else c.eps_v.assign(c.eps_a.size(), 0.0);
    if (c.eps_a.front() != 0 || c.eps_v.front() != 0)
      out.warnings.push_back(fmt::format("{}: strains re-zeroed at the first reading (line {})", file, data->lines.front()));
    rezero_strain(c.eps_a);
    const double ev0 = c.eps_v.front();
    for (double& v : c.eps_v) v -= ev0;
    const std::size_t n = c.eps_a.size();
    if (auto* p = col(m.p)) {
      c.p = *p;
    } else if (col(m.u) && col(m.cell)) {
      for (std::size_t i = 0; i < n; ++i) c.p.push_back((*col(m.cell))[i] - (*col(m.u))[i] + c.q[i] / 3.0);
    } else {
      for (std::size_t i = 0; i < n; ++i) c.p.push_back(m.p0 - (*col(m.du))[i] + c.q[i] / 3.0);
    }
    if (auto* d = col(m.du)) c.du = *d;
    else if (auto* u = col(m.u)) {
      for (double x : *u) c.du.push_back(x - u->front());
    }
    if (auto* e = col(m.e)) c.e = *e;
  }
  c.name = file;
  c.e0 = m.e0;
  c.cu = m.cu;
  if (std::isfinite(m.p0)) c.p0 = m.p0;
  c.loading = m.loading;
  if (c.loading == Loading::Unknown) {
    double evmax = 0;
    for (double v : c.eps_v) evmax = std::max(evmax, std::abs(v));
    c.loading = evmax > 1e-4 ? Loading::Drained : Loading::Undrained;
    out.warnings.push_back(fmt::format("{}: loading not given; taken as {} from the volumetric strain (max |eps_v| = {:.3g})",
                                       file, analysis::to_string(c.loading), evmax));
  }
  if (auto v = analysis::validate(c); !v) return make_error("{}: {}", file, v.error().message);
  out.curve = std::move(c);
  return out;
}

Expected<LabRead> read_lab_csv(const std::filesystem::path& path, const ColumnMap& map) {
  auto text = read_text(path);
  if (!text) return text.error();
  return parse_lab_csv(*text, path.string(), map);
}

}  // namespace grainlab::labdata
