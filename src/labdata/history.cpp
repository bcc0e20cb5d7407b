#include "labdata/history.hpp"

#include <algorithm>
#include <cmath>

namespace grainlab::labdata {
namespace fs = std::filesystem;
using analysis::Loading;

const std::vector<std::string>& history_columns() {
  static const std::vector<std::string> c = {
      "t_s",        "eps_a",     "eps_v",        "eps_d",          "sigma1_kPa",      "sigma2_kPa",
      "sigma3_kPa", "q_kPa",     "p_kPa",        "du_kPa",         "e_void",          "z",
      "unbalanced_max", "unbalanced_mean", "inertial_number", "kinetic_J", "q_lw_kPa", "p_lw_kPa",
      "sliding_fraction", "q_ms_kPa", "p_ms_kPa", "e_ms"};
  return c;
}

const std::vector<std::string>& history_required_columns() {
  static const std::vector<std::string> c = {"eps_a", "eps_v", "q_kPa", "p_kPa"};
  return c;
}

Expected<RunData> parse_history(std::string_view text, const std::string& file) {
  auto rows = split_rows(text, file, ',');
  if (!rows) return rows.error();
  if (rows->empty()) return make_error("{}: empty file (expected a history.csv header)", file);
  Table t;
  t.file = file;
  t.header = rows->front();
  t.rows.assign(rows->begin() + 1, rows->end());
  if (auto w = check_row_widths(t); !w) return w.error();
  std::vector<std::size_t> cols;
  for (const auto& name : history_required_columns()) {
    auto c = t.require(name, "history.csv column");
    if (!c) return c.error();
    cols.push_back(*c);
  }
  std::vector<std::string> names = history_required_columns();
  for (std::size_t i = 0; i < t.header.fields.size(); ++i)
    if (std::find(cols.begin(), cols.end(), i) == cols.end() && !t.header.fields[i].empty()) {
      cols.push_back(i);
      names.push_back(t.header.fields[i]);
    }
  // Gaps in optional columns must not drop rows: read required ones first, then each optional.
  std::vector<const Row*> rp;
  for (const Row& r : t.rows) rp.push_back(&r);
  auto req = numeric_columns(t, {cols[0], cols[1], cols[2], cols[3]}, rp);
  if (!req) return req.error();
  RunData run;
  run.read.format = "history";
  run.read.warnings = req->gaps;
  std::vector<const Row*> kept;
  {
    std::size_t j = 0;
    for (const Row* r : rp)
      if (j < req->lines.size() && r->line == req->lines[j]) kept.push_back(r), ++j;
  }
  for (std::size_t k = 0; k < 4; ++k) run.columns[names[k]] = req->values[k];
  for (std::size_t k = 4; k < cols.size(); ++k) {
    auto opt = numeric_columns(t, {cols[k]}, kept);
    if (!opt) return opt.error();
    if (!opt->gaps.empty()) {
      run.read.warnings.push_back(fmt::format("{}: column '{}' has {} empty cells (first: {}); column not used", file,
                                              printable(names[k]), opt->gaps.size(), opt->gaps.front()));
      continue;
    }
    run.columns[names[k]] = opt->values[0];
  }
  if (kept.size() < 3) return make_error("{}: only {} complete rows; at least 3 are needed", file, kept.size());
  analysis::TestCurve& c = run.read.curve;
  c.name = file;
  c.eps_a = run.columns["eps_a"];
  c.eps_v = run.columns["eps_v"];
  for (double v : run.columns["q_kPa"]) c.q.push_back(v * 1e3);
  for (double v : run.columns["p_kPa"]) c.p.push_back(v * 1e3);
  if (run.columns.count("du_kPa"))
    for (double v : run.columns["du_kPa"]) c.du.push_back(v * 1e3);
  if (run.columns.count("e_void")) c.e = run.columns["e_void"];
  return run;
}

namespace {
Expected<double> number_at(const nlohmann::json& s, const std::string& ptr, const std::string& file) {
  const nlohmann::json::json_pointer p(ptr);
  if (!s.contains(p) || s.at(p).is_null()) return analysis::nan;
  const auto& v = s.at(p);
  if (!v.is_number()) return make_error("{}: key '{}': expected a number, got {}", file, ptr, v.dump());
  return v.get<double>();
}
}  // namespace

bool summary_schema_accepted(const nlohmann::json& schema) {
  return schema == summary_schema || schema == "grainlab.summary/1";
}

Expected<void> apply_summary(const nlohmann::json& s, const std::string& file, analysis::TestCurve& c) {
  if (!s.is_object()) return make_error("{}: expected a JSON object", file);
  if (s.contains("schema") && !summary_schema_accepted(s["schema"]))
    return make_error("{}: key '/schema': expected \"{}\" (or the older \"grainlab.summary/1\"), got {}", file,
                      summary_schema, s["schema"].dump());
  if (s.contains("/test/name"_json_pointer)) {
    if (!s["test"]["name"].is_string()) return make_error("{}: key '/test/name': expected a string", file);
    c.name = s["test"]["name"].get<std::string>();
  }
  if (s.contains("/test/loading"_json_pointer)) {
    const auto& l = s["test"]["loading"];
    c.loading = l.is_string() ? analysis::loading_from_string(l.get<std::string>()) : Loading::Unknown;
    if (c.loading == Loading::Unknown)
      return make_error("{}: key '/test/loading': expected \"CIDC\" or \"CIUC\", got {}", file, l.dump());
  }
  auto p0 = number_at(s, "/test/p0_kPa", file);
  if (!p0) return p0.error();
  if (std::isfinite(*p0)) c.p0 = *p0 * 1e3;
  auto e0 = number_at(s, "/specimen/e0", file);
  if (!e0) return e0.error();
  if (std::isfinite(*e0)) c.e0 = *e0;
  auto cu = number_at(s, "/specimen/grading/cu", file);
  if (!cu) return cu.error();
  if (std::isfinite(*cu)) c.cu = *cu;
  return {};
}

Expected<RunData> read_run(const fs::path& path) {
  const fs::path hist = fs::is_directory(path) ? path / "history.csv" : path;
  if (!fs::exists(hist)) return make_error("{}: no history.csv there", path.string());
  auto text = read_text(hist);
  if (!text) return text.error();
  auto run = parse_history(*text, hist.string());
  if (!run) return run.error();
  run->dir = hist.parent_path();
  const fs::path sum = run->dir / "summary.json";
  run->read.curve.name = run->dir.filename().string();
  if (fs::exists(sum)) {
    auto st = read_text(sum);
    if (!st) return st.error();
    try {
      run->summary = nlohmann::json::parse(*st);
    } catch (const nlohmann::json::parse_error& e) {
      return make_error("{}: invalid JSON at byte {}: {}", sum.string(), e.byte, e.what());
    }
    if (auto a = apply_summary(run->summary, sum.string(), run->read.curve); !a) return a.error();
  } else {
    run->read.warnings.push_back(fmt::format("{}: no summary.json beside it: loading type from eps_v, Cu unknown", hist.string()));
  }
  analysis::TestCurve& c = run->read.curve;
  if (c.loading == Loading::Unknown) {
    double m = 0;
    for (double v : c.eps_v) m = std::max(m, std::abs(v));
    c.loading = m > 1e-6 ? Loading::Drained : Loading::Undrained;
  }
  if (auto v = analysis::validate(c); !v) return make_error("{}: {}", hist.string(), v.error().message);
  return run;
}

Expected<RunData> read_test(const fs::path& path, const InputOptions& o) {
  if (fs::is_directory(path)) return read_run(path);
  auto text = read_text(path);
  if (!text) return text.error();
  if (looks_like_gdslab(*text)) {
    auto g = parse_gdslab(*text, path.string(), o.gds);
    if (!g) return g.error();
    RunData r;
    r.read = std::move(static_cast<LabRead&>(*g));
    r.dir = path.parent_path();
    return r;
  }
  // A history.csv: named so, or its header has grainlab's column names.
  const std::string first = std::string(text->substr(0, text->find('\n')));
  if (path.filename() == "history.csv" ||
      (first.find("eps_a") != std::string::npos && first.find("q_kPa") != std::string::npos && !o.have_map))
    return read_run(path);
  if (!o.have_map)
    return make_error("{}: neither a grainlab history.csv nor a GDSLAB export; give a column mapping "
                      "(--map eps_a=COLUMN --map q=COLUMN ... or --mapping FILE.toml)", path.string());
  auto l = parse_lab_csv(*text, path.string(), o.map);
  if (!l) return l.error();
  RunData r;
  r.read = std::move(*l);
  r.dir = path.parent_path();
  return r;
}

}  // namespace grainlab::labdata
