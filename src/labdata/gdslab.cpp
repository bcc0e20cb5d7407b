#include "labdata/gdslab.hpp"

#include <algorithm>
#include <cmath>

namespace grainlab::labdata {
using analysis::Loading;

bool looks_like_gdslab(std::string_view text) {
  const std::string head = lower(text.substr(0, std::min<std::size_t>(text.size(), 20000)));
  return head.find("start of repeated data") != std::string::npos;
}

namespace {

// The unit written in the header, else the GDSLAB default; an unknown or wrong unit is an error.
Expected<double> col_factor(const Table& t, std::size_t col, const char* dflt, Quantity q) {
  auto u = column_unit(t, col, q, "", "", dflt);
  if (!u) return u.error();
  return u->factor;
}

// Reads a header value such as "Initial Height (mm)" → metres.
double header_length(const std::map<std::string, std::string>& h, const char* key) {
  for (const auto& [k, v] : h) {
    if (lower(k).rfind(lower(key), 0) != 0) continue;
    std::string u = unit_of(k);
    if (u.empty()) u = "mm";
    auto f = unit_factor(u, Quantity::Length);
    try {
      std::size_t used = 0;
      const double x = std::stod(v, &used);
      if (f && std::isfinite(x)) return x * *f;
    } catch (...) {
    }
  }
  return analysis::nan;
}

}  // namespace

Expected<GdsRead> parse_gdslab(std::string_view text, const std::string& file, const GdsOptions& o) {
  auto rows = split_rows(text, file, ',', false);
  if (!rows) return rows.error();
  GdsRead out;
  out.format = "gdslab";
  std::size_t k = 0;
  for (; k < rows->size(); ++k) {
    const Row& r = (*rows)[k];
    if (lower(r.fields[0]) == "start of repeated data") break;
    if (r.fields.size() >= 2) out.header[r.fields[0]] = r.fields[1];
    else out.header[r.fields[0]] = "";
  }
  if (k == rows->size()) return make_error("{}: no \"Start of Repeated Data\" row: not a GDSLAB export", file);
  if (k + 1 >= rows->size()) return make_error("{}:{}: no column header after \"Start of Repeated Data\"", file, (*rows)[k].line);
  Table t;
  t.file = file;
  t.header = (*rows)[k + 1];
  t.rows.assign(rows->begin() + static_cast<std::ptrdiff_t>(k + 2), rows->end());
  if (auto w = check_row_widths(t); !w) return w.error();

  auto stage_col = t.require("Stage Number", "stage of each reading");
  if (!stage_col) return stage_col.error();
  // Stage numbers: every row must have one.
  std::vector<int> row_stage;
  for (const Row& r : t.rows) {
    if (*stage_col >= r.fields.size() || r.fields[*stage_col].empty())
      return make_error("{}:{}: column {} ('{}') is empty: every reading needs its stage", file, r.line, *stage_col + 1,
                        printable(t.header.fields[*stage_col]));
    auto v = parse_number(t, r, *stage_col);
    if (!v) return v.error();
    if (*v != std::floor(*v) || std::abs(*v) > 1e6)
      return make_error("{}:{}: column {} ('{}'): expected a whole stage number, got '{}'", file, r.line,
                        *stage_col + 1, printable(t.header.fields[*stage_col]), printable(r.fields[*stage_col], 40));
    row_stage.push_back(static_cast<int>(*v));
    if (std::find(out.stages.begin(), out.stages.end(), row_stage.back()) == out.stages.end())
      out.stages.push_back(row_stage.back());
  }
  if (out.stages.empty()) return make_error("{}: no readings below the header (line {})", file, t.header.line);
  out.stage = o.stage >= 0 ? o.stage : out.stages.back();
  if (std::find(out.stages.begin(), out.stages.end(), out.stage) == out.stages.end()) {
    std::string have;
    for (int s : out.stages) have += (have.empty() ? "" : ", ") + std::to_string(s);
    return make_error("{}: no stage {} (stages present: {})", file, out.stage, have);
  }
  std::vector<const Row*> rp;
  for (std::size_t i = 0; i < t.rows.size(); ++i)
    if (row_stage[i] == out.stage) rp.push_back(&t.rows[i]);

  analysis::TestCurve c;
  if (o.raw) {
    RawReadings r;
    r.h0 = std::isfinite(o.h0) ? o.h0 : header_length(out.header, "Initial Height");
    r.d0 = std::isfinite(o.d0) ? o.d0 : header_length(out.header, "Initial Diameter");
    std::vector<std::size_t> cols;
    std::vector<double> f;
    struct W { const char* name; const char* role; const char* unit; Quantity q; };
    for (W w : {W{"Load Cell", "axial load", "kN", Quantity::Force}, W{"Axial Displacement", "axial displacement", "mm", Quantity::Length},
                W{"Radial Pressure", "cell pressure", "kPa", Quantity::Stress}, W{"Pore Pressure", "pore pressure", "kPa", Quantity::Stress}}) {
      auto ci = t.require(w.name, w.role);
      if (!ci) return ci.error();
      auto fi = col_factor(t, *ci, w.unit, w.q);
      if (!fi) return fi.error();
      cols.push_back(*ci);
      f.push_back(*fi);
    }
    auto data = numeric_columns(t, cols, rp);
    if (!data) return data.error();
    out.warnings = data->gaps;
    if (data->lines.size() < 3) return make_error("{}: stage {} has only {} complete readings", file, out.stage, data->lines.size());
    for (std::size_t j = 0; j < cols.size(); ++j)
      for (double& v : data->values[j]) v *= f[j];
    r.load = data->values[0];
    r.disp = data->values[1];
    r.cell = data->values[2];
    r.u = data->values[3];
    auto cr = curve_from_raw(r);
    if (!cr) return make_error("{}: {}", file, cr.error().message);
    c = std::move(*cr);
  } else {
    auto ea = t.require("Axial Strain", "axial strain");
    if (!ea) return ea.error();
    auto q = t.require("Deviator Stress", "deviator stress q");
    if (!q) return q.error();
    std::vector<std::size_t> cols = {*ea, *q};
    std::vector<double> f;
    for (auto [ci, unit, kind] : {std::tuple{*ea, "%", Quantity::Strain}, std::tuple{*q, "kPa", Quantity::Stress}}) {
      auto fi = col_factor(t, ci, unit, kind);
      if (!fi) return fi.error();
      f.push_back(*fi);
    }
    auto pcol = t.find("Eff. Cambridge p'");
    auto ucol = t.find("Pore Pressure");
    auto rcol = t.find("Radial Pressure");
    auto vcol = t.find("Volumetric Strain");
    if (!pcol && !(ucol && rcol))
      return make_error("{}:{}: missing column 'Eff. Cambridge p'' (or both 'Radial Pressure' and 'Pore Pressure') to form p'",
                        file, t.header.line);
    const std::size_t ip = cols.size();
    if (pcol) cols.push_back(*pcol), f.push_back(0);
    const std::size_t iu = cols.size();
    if (ucol) cols.push_back(*ucol), f.push_back(0);
    const std::size_t ir = cols.size();
    if (rcol) cols.push_back(*rcol), f.push_back(0);
    const std::size_t iv = cols.size();
    if (vcol) cols.push_back(*vcol), f.push_back(0);
    for (std::size_t j = 2; j < cols.size(); ++j) {
      auto fi = col_factor(t, cols[j], j == iv && vcol ? "%" : "kPa", j == iv && vcol ? Quantity::Strain : Quantity::Stress);
      if (!fi) return fi.error();
      f[j] = *fi;
    }
    auto data = numeric_columns(t, cols, rp);
    if (!data) return data.error();
    out.warnings = data->gaps;
    if (data->lines.size() < 3) return make_error("{}: stage {} has only {} complete readings", file, out.stage, data->lines.size());
    for (std::size_t j = 0; j < cols.size(); ++j)
      for (double& v : data->values[j]) v *= f[j];
    c.eps_a = data->values[0];
    c.q = data->values[1];
    rezero_strain(c.eps_a);
    const std::size_t n = c.eps_a.size();
    if (vcol) {
      c.eps_v = data->values[iv];
      const double v0 = c.eps_v.front();
      for (double& v : c.eps_v) v -= v0;
    } else {
      c.eps_v.assign(n, 0.0);
    }
    if (pcol) c.p = data->values[ip];
    else
      for (std::size_t i = 0; i < n; ++i) c.p.push_back(data->values[ir][i] - data->values[iu][i] + c.q[i] / 3.0);
    if (ucol)
      for (std::size_t i = 0; i < n; ++i) c.du.push_back(data->values[iu][i] - data->values[iu][0]);
    out.warnings.push_back(fmt::format("{}: stage {} read; strains re-zeroed at its first reading (line {})", file,
                                       out.stage, data->lines.front()));
  }
  c.name = file;
  c.cu = o.cu;
  c.e0 = o.e0;
  c.loading = o.loading;
  if (c.loading == Loading::Unknown) {
    double evmax = 0;
    for (double v : c.eps_v) evmax = std::max(evmax, std::abs(v));
    c.loading = evmax > 1e-4 ? Loading::Drained : Loading::Undrained;
  }
  if (auto v = analysis::validate(c); !v) return make_error("{}: {}", file, v.error().message);
  out.curve = std::move(c);
  return out;
}

Expected<GdsRead> read_gdslab(const std::filesystem::path& path, const GdsOptions& o) {
  auto text = read_text(path);
  if (!text) return text.error();
  return parse_gdslab(*text, path.string(), o);
}

}  // namespace grainlab::labdata
