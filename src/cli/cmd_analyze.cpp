// grainlab analyze FILE...: SPEC §8 results of each test (history.csv or run folder, GDSLAB
// export, mapped lab CSV/TSV) and the SPEC §9 fits across gradings. docs/analysis.md.
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analysis/results_json.hpp"
#include "cli/command.hpp"
#include "core/output_dir.hpp"
#include "labdata/analyze_run.hpp"
#include "labdata/history.hpp"
#include "labdata/index_table.hpp"
#include "report/report.hpp"

namespace grainlab::cli {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

struct AnalyzeArgs {
  std::vector<std::string> files;
  int stage = -1;
  bool raw = false;
  double h0_mm = analysis::nan, d0_mm = analysis::nan;
  std::vector<std::string> maps;
  std::string mapping_file;
  std::string loading;
  std::vector<double> cu;
  std::string index_file;
  std::string format = "table";
  bool json_out = false;
  std::string out_dir;
  analysis::AnalysisOptions opt;
};

std::string safe_name(std::string s) {
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  return s.empty() ? "test" : s;
}

json fit_json(const std::vector<double>& x, const std::vector<double>& y, const std::vector<std::string>& names) {
  json j = {{"points", json::array()}};
  for (std::size_t i = 0; i < x.size(); ++i) j["points"].push_back({{"name", names[i]}, {"cu", x[i]}, {"y", y[i]}});
  auto f = analysis::fit_exponential(x, y);
  if (!f) {
    j["status"] = f.error().message;
    return j;
  }
  j["status"] = "ok";
  j["fit"] = analysis::to_json(*f);
  return j;
}

std::string fit_line(const std::string& what, const json& j) {
  if (j["status"] != "ok") return fmt::format("  {:<18} not fitted: {}\n", what, j["status"].get<std::string>());
  const auto& f = j["fit"];
  return fmt::format("  {:<18} a = {:.5g}, b = {:.5g}, c = {:.5g}, R² = {:.4f} (n = {})\n", what, f["a"].get<double>(),
                     f["b"].get<double>(), f["c"].get<double>(), f["r2"].get<double>(), f["n"].get<std::size_t>());
}


// How the files are read: the mapping (file and --map), raw units, the specimen's size, the stage.
std::optional<Failure> input_options(const AnalyzeArgs& a, labdata::InputOptions& in) {
  if (!a.mapping_file.empty()) {
    auto m = labdata::read_mapping_file(a.mapping_file);
    if (!m) return Failure{exit_bad_input, m.error().message};
    in.map = *m;
    in.have_map = true;
  }
  for (const auto& kv : a.maps) {
    if (auto r = labdata::apply_mapping(in.map, kv); !r)
      return Failure{exit_bad_input, fmt::format("--map {}: {}", kv, r.error().message)};
    in.have_map = true;
  }
  if (a.raw) in.map.raw = true;
  if (std::isfinite(a.h0_mm)) in.map.h0 = a.h0_mm * 1e-3;
  if (std::isfinite(a.d0_mm)) in.map.d0 = a.d0_mm * 1e-3;
  in.gds.stage = a.stage;
  in.gds.raw = a.raw;
  in.gds.h0 = in.map.h0;
  in.gds.d0 = in.map.d0;
  if (!a.loading.empty()) {
    const auto l = analysis::loading_from_string(a.loading);
    if (l == analysis::Loading::Unknown)
      return Failure{exit_bad_input, fmt::format("--loading: expected CIDC or CIUC, got '{}'", a.loading)};
    in.map.loading = in.gds.loading = l;
  }
  return std::nullopt;
}

// The tests to analyse: the files given, a study folder (no history.csv of its own) standing
// for the runs below it.
std::optional<Failure> test_files(const AnalyzeArgs& a, std::vector<std::string>& files) {
  // A study folder (no history.csv of its own) stands for the runs below it.
  for (const auto& f : a.files) {
    if (fs::is_directory(f) && !fs::exists(fs::path(f) / "history.csv")) {
      auto runs = report::find_runs(f);
      if (!runs) return Failure{exit_bad_input, runs.error().message};
      for (const auto& r : *runs) files.push_back(r.string());
    } else {
      files.push_back(f);
    }
  }
  if (!a.cu.empty() && a.cu.size() != files.size())
    return Failure{exit_bad_input, fmt::format("--cu given {} times for {} tests (give one per test, in order)",
                                               a.cu.size(), files.size())};
  return std::nullopt;
}

// Each test read and analysed (SPEC §8), its warnings on stderr and in `out`.
std::optional<Failure> analyze_files(const AnalyzeArgs& a, const labdata::InputOptions& in,
                                     const std::vector<std::string>& files, std::vector<analysis::TestResults>& results,
                                     json& out) {
  for (std::size_t i = 0; i < files.size(); ++i) {
    auto run = labdata::read_test(files[i], in);
    if (!run) return Failure{exit_bad_input, run.error().message};
    for (const auto& w : run->read.warnings) {
      fmt::print(stderr, "warning: {}\n", w);
      out["warnings"].push_back(w);
    }
    analysis::TestCurve& c = run->read.curve;
    if (!a.cu.empty()) c.cu = a.cu[i];
    if (std::isfinite(in.map.cu) && !std::isfinite(c.cu)) c.cu = in.map.cu;
    if (std::isfinite(in.map.e0) && !std::isfinite(c.e0)) c.e0 = in.map.e0;
    auto r = labdata::analyze_run(*run, files[i], a.opt);
    if (!r) return Failure{exit_failure, r.error().message};
    out["tests"].push_back(std::move(r->json));
    results.push_back(std::move(r->results));
  }
  return std::nullopt;
}

// Across gradings (SPEC §9): fits of q_s and q_pt versus Cu, where at least 3 tests have them.
std::string cu_fits(const std::vector<analysis::TestResults>& results, json& out) {
  std::vector<double> xs, ys, xp, yp;
  std::vector<std::string> ns, np;
  for (const auto& r : results) {
    // q_s is the undrained shear strength: drained tests stay out of the fits.
    if (!std::isfinite(r.cu) || r.loading == analysis::Loading::Drained) continue;
    if (r.q_s.reached) xs.push_back(r.cu), ys.push_back(r.q_s.q / 1e3), ns.push_back(r.name);
    if (r.pt.kind == analysis::PtKind::Found || r.pt.kind == analysis::PtKind::Liquefied)
      xp.push_back(r.cu), yp.push_back(r.pt.point.q / 1e3), np.push_back(r.name);
  }
  std::string fits_text;
  if (results.size() >= 2) {
    out["fits"]["q_s_kPa"] = fit_json(xs, ys, ns);
    out["fits"]["q_pt_kPa"] = fit_json(xp, yp, np);
    fits_text += "Fits y = a + b·exp(−c·Cu) across tests:\n" + fit_line("q_s [kPa]", out["fits"]["q_s_kPa"]) +
                 fit_line("q_pt [kPa]", out["fits"]["q_pt_kPa"]);
  }
  return fits_text;
}

// An index table (--index): fits of e0, e_max, e_min versus Cu per material, and each row's D_r.
std::optional<Failure> index_table_fits(const AnalyzeArgs& a, json& out, std::string& fits_text) {
  auto rows = labdata::read_index_table(a.index_file);
  if (!rows) return Failure{exit_bad_input, rows.error().message};
  std::map<std::string, std::vector<labdata::IndexRow>> by;
  for (const auto& r : *rows) by[r.material].push_back(r);
  json ij = json::object();
  for (const auto& [mat, rs] : by) {
    const std::string key = mat.empty() ? "all" : mat;
    fits_text += fmt::format("Index table {} ({}):\n", a.index_file, key);
    json mj;
    for (auto [name, member] : {std::pair{"e0", &labdata::IndexRow::e0}, std::pair{"e_max", &labdata::IndexRow::e_max},
                                std::pair{"e_min", &labdata::IndexRow::e_min}}) {
      std::vector<double> x, y;
      std::vector<std::string> n;
      for (const auto& r : rs)
        if (std::isfinite(r.*member)) x.push_back(r.cu), y.push_back(r.*member), n.push_back(fmt::format("line {}", r.line));
      if (x.empty()) continue;
      mj[name] = fit_json(x, y, n);
      fits_text += fit_line(name, mj[name]);
    }
    json dr = json::array();
    for (const auto& r : rs) {
      if (!std::isfinite(r.e0) || !std::isfinite(r.e_max) || !std::isfinite(r.e_min)) continue;
      auto d = analysis::relative_density(r.e0, r.e_max, r.e_min);
      if (!d) return Failure{exit_bad_input, fmt::format("{}:{}: {}", a.index_file, r.line, d.error().message)};
      dr.push_back({{"cu", r.cu}, {"dr", *d}, {"dr_given", std::isfinite(r.dr) ? json(r.dr) : json(nullptr)}});
      fits_text += fmt::format("  Cu = {:<5} D_r = {:.1f} %\n", r.cu, *d * 100);
    }
    if (!dr.empty()) mj["relative_density"] = dr;
    ij[key] = mj;
  }
  out["index"] = ij;
  return std::nullopt;
}

// -o DIR: results.csv, results.json, results.txt and one d²W CSV per test.
std::optional<Failure> write_outputs(const AnalyzeArgs& a, const std::vector<analysis::TestResults>& results, json& out,
                                     const std::string& csv, const std::string& table) {
  std::vector<std::string> outputs = {"results.csv", "results.json", "results.txt"};
  std::set<std::string> used;
  std::vector<std::string> d2w_names;
  for (std::size_t i = 0; i < results.size(); ++i) {
    std::string n = "d2w_" + safe_name(fs::path(results[i].name).stem().string());
    std::string cand = n + ".csv";
    for (int k = 2; used.count(cand); ++k) cand = fmt::format("{}-{}.csv", n, k);
    used.insert(cand);
    d2w_names.push_back(cand);
    outputs.push_back(cand);
  }
  auto dir = prepare_output_dir(a.out_dir, outputs);
  if (!dir) return Failure{exit_bad_input, dir.error().message};
  for (std::size_t i = 0; i < results.size(); ++i) {
    out["tests"][i]["d2w_csv"] = d2w_names[i];
    if (auto w = write_text_file_atomic(*dir / d2w_names[i], analysis::d2w_csv(results[i])); !w)
      return Failure{exit_failure, w.error().message};
  }
  for (auto [name, text] : {std::pair<std::string, std::string>{"results.csv", csv}, {"results.json", out.dump(2) + "\n"},
                            {"results.txt", table}})
    if (auto w = write_text_file_atomic(*dir / name, text); !w) return Failure{exit_failure, w.error().message};
  fmt::print(stderr, "grainlab analyze: wrote {}\n", dir->string());
  return std::nullopt;
}

int run_analyze(const AnalyzeArgs& a) {
  auto fail = [](const Failure& f) {
    fmt::print(stderr, "grainlab analyze: {}\n", f.message);
    return f.code;
  };
  labdata::InputOptions in;
  if (auto f = input_options(a, in)) return fail(*f);
  std::vector<std::string> files;
  if (auto f = test_files(a, files)) return fail(*f);
  std::vector<analysis::TestResults> results;
  json out = {{"schema", "grainlab.analyze/1"}, {"tests", json::array()}, {"warnings", json::array()}};
  if (auto f = analyze_files(a, in, files, results, out)) return fail(*f);
  std::string fits_text = cu_fits(results, out);
  if (!a.index_file.empty())
    if (auto f = index_table_fits(a, out, fits_text)) return fail(*f);

  const std::string table = analysis::results_table(results) + (fits_text.empty() ? "" : "\n" + fits_text);
  std::string csv = analysis::results_csv_header();
  for (const auto& r : results) csv += analysis::results_csv_row(r);
  if (!a.out_dir.empty())
    if (auto f = write_outputs(a, results, out, csv, table)) return fail(*f);
  const std::string fmt_out = a.json_out ? "json" : a.format;
  if (fmt_out == "json") fmt::print("{}\n", out.dump(2));
  else if (fmt_out == "csv") fmt::print("{}", csv);
  else fmt::print("{}", table);
  return exit_ok;
}

}  // namespace

void add_analyze_command(CLI::App& app) {
  auto args = std::make_shared<AnalyzeArgs>();
  auto* sub = app.add_subcommand("analyze", "Results of triaxial tests (SPEC §8) and fits across gradings (§9)");
  sub->add_option("FILE", args->files,
                  "history.csv, run or study folder, GDSLAB export, or lab CSV/TSV (with --map/--mapping)")
      ->required();
  sub->add_option("--stage", args->stage, "GDSLAB: stage number to read (default: the last stage)");
  sub->add_flag("--raw", args->raw, "raw readings: load, displacement, cell and pore pressure (area-corrected)");
  sub->add_option("--h0-mm", args->h0_mm, "raw mode: specimen height at the start of shear [mm]");
  sub->add_option("--d0-mm", args->d0_mm, "raw mode: specimen diameter at the start of shear [mm]");
  sub->add_option("--map", args->maps, "lab CSV column mapping KEY=COLUMN (eps_a, q, p, u, du, eps_v, cell, ...)");
  sub->add_option("--mapping", args->mapping_file, "lab CSV column mapping as a TOML file");
  sub->add_option("--loading", args->loading, "CIDC or CIUC (default: from the file or its volumetric strain)");
  sub->add_option("--cu", args->cu, "Cu of each FILE, in order (default: from summary.json or the mapping)");
  sub->add_option("--index", args->index_file, "index table (cu, e0, e_max, e_min, dr_percent) to fit versus Cu");
  sub->add_option("--format", args->format, "stdout: table, csv or json")->check(CLI::IsMember({"table", "csv", "json"}));
  sub->add_flag("--json", args->json_out, "print results as one JSON document (same as --format json)");
  sub->add_option("-o,--output", args->out_dir, "write results.csv, results.json, results.txt and d2w_*.csv here");
  sub->add_option("--q-s-strain", args->opt.q_s_strain, "axial strain of q_s [-]")->capture_default_str();
  sub->add_option("--window", args->opt.smoothing_window, "smoothing window in axial strain [-]")->capture_default_str();
  sub->add_option("--onset-k", args->opt.onset_k, "onset: standard errors below zero")->capture_default_str();
  sub->add_option("--cs-window", args->opt.cs_window, "critical state from the last part of this width [-]")
      ->capture_default_str();
  register_command(app, sub, [args] { return run_analyze(*args); });
}

}  // namespace grainlab::cli
