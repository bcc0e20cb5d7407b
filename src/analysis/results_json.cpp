#include "analysis/results_json.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace grainlab::analysis {
namespace {

using nlohmann::json;

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json kpa(double v) { return num(v / 1e3); }

json point_json(const StatePoint& p) {
  return json{{"eps_a", num(p.eps_a)}, {"eps_v", num(p.eps_v)}, {"q_kPa", kpa(p.q)}, {"p_kPa", kpa(p.p)}};
}

std::string cell(double v, const char* f = "{:.6g}") {
  return std::isfinite(v) ? fmt::format(fmt::runtime(f), v) : std::string();
}

}  // namespace

json to_json(const CriticalState& c) {
  // Only a stationary window is a critical state; for another the window's stress ratio is kept
  // apart (M_window) and φ_cs is not reported.
  const bool cs = c.valid && c.stationary;
  return {{"status", !c.valid ? "too_few_points" : cs ? "found" : "not_reached"},
          {"M", cs ? num(c.M) : json(nullptr)},
          {"phi_cs_deg", cs ? num(c.phi_cs * 180.0 / M_PI) : json(nullptr)},
          {"e_cs", cs ? num(c.e_cs) : json(nullptr)},
          {"M_window", num(c.M)},
          {"q_change_over_window", num(c.q_change)},
          {"e_cs_status", std::isfinite(c.e_cs) ? "found" : "none"},
          {"eps_a_from", num(c.eps_from)},
          {"eps_a_to", num(c.eps_to)},
          {"n_points", c.n},
          {"dq_deps_a_kPa", kpa(c.dq_deps)},
          {"deps_v_deps_a", num(c.deps_v_deps)}};
}

json interior_critical_state_json(const std::vector<double>& eps_a, const std::vector<double>& eps_v,
                                  const std::vector<double>& q, const std::vector<double>& p,
                                  const std::vector<double>& e, const AnalysisOptions& o) {
  TestCurve c;
  const std::size_t n = std::min({eps_a.size(), eps_v.size(), q.size(), p.size(), e.size()});
  for (std::size_t k = 0; k < n; ++k) {
    if (!(std::isfinite(q[k]) && std::isfinite(p[k]) && std::isfinite(e[k]))) continue;
    c.eps_a.push_back(eps_a[k]);
    c.eps_v.push_back(eps_v[k]);
    c.q.push_back(q[k]);
    c.p.push_back(p[k]);
    c.e.push_back(e[k]);
  }
  if (c.eps_a.size() < 2) return {{"status", "no_measurement_sphere"}};
  json j = to_json(critical_state(c, o));
  j["source"] = "measurement sphere (q_ms_kPa, p_ms_kPa, e_ms)";
  return j;
}

json to_json(const TestResults& r) {
  json j;
  j["schema"] = results_schema;
  j["name"] = r.name;
  j["loading"] = std::string(to_string(r.loading));
  j["cu"] = num(r.cu);
  j["p0_kPa"] = kpa(r.p0);
  j["e0"] = num(r.e0);
  j["n_points"] = r.n_points;
  j["eps_a_max"] = num(r.eps_a_max);

  json qs = {{"eps_a", num(r.options.q_s_strain)}};
  if (r.q_s.reached) {
    qs["status"] = "found";
    qs["q_kPa"] = kpa(r.q_s.q);
    qs["p_kPa"] = kpa(r.q_s.p);
  } else {
    qs["status"] = "not_reached";
    qs["note"] = fmt::format("the test ends at eps_a = {:.4g}", r.eps_a_max);
    qs["q_kPa"] = nullptr;
    qs["p_kPa"] = nullptr;
  }
  j["q_s"] = qs;

  json pk = point_json(r.peak);
  pk["status"] = r.peak.index + 1 == r.n_points ? "at_end" : "found";
  j["peak"] = pk;

  json fp = r.first_peak.found ? point_json(r.first_peak.point) : json{{"eps_a", nullptr}, {"q_kPa", nullptr}};
  fp["status"] = r.first_peak.found ? "found" : "none";
  j["first_local_peak"] = fp;

  json pt = r.pt.kind == PtKind::None ? json{{"eps_a", nullptr}, {"q_kPa", nullptr}, {"p_kPa", nullptr}}
                                      : point_json(r.pt.point);
  pt["status"] = std::string(to_string(r.pt.kind));
  pt["p_min_over_p0"] = num(r.pt.p_min_ratio);
  j["phase_transformation"] = pt;

  json cs;
  if (r.loading == Loading::Undrained) {
    cs = {{"status", "not_applicable"}, {"note", "undrained: see phase_transformation"}};
  } else {
    cs = r.characteristic.kind == CharKind::None ? json{{"eps_a", nullptr}} : point_json(r.characteristic.point);
    cs["status"] = std::string(to_string(r.characteristic.kind));
  }
  j["characteristic_state"] = cs;

  j["critical_state"] = to_json(r.critical);

  double dmin = 0, nmin = 0;
  std::size_t nneg = 0;
  for (std::size_t k = 0; k < r.d2w.d2w.size(); ++k) {
    dmin = std::min(dmin, r.d2w.d2w[k]);
    nmin = std::min(nmin, r.d2w.d2w_norm[k]);
    nneg += r.d2w.d2w[k] < 0;
  }
  j["second_order_work"] = {{"n_increments", r.d2w.d2w.size()},
                            {"n_negative_increments", nneg},
                            {"min_d2w_kPa", kpa(dmin)},
                            {"min_d2w_norm", num(nmin)}};
  const double L = r.options.onset_persistence > 0 ? r.options.onset_persistence : r.options.smoothing_window;
  j["instability_onset"] = {
      {"status", r.onset.found ? "found" : "none"},
      {"eps_a", r.onset.found ? num(r.onset.eps_a) : json(nullptr)},
      {"rule", {{"name", "smoothed-d2W-significant-run"},
                {"smoothing_window", r.options.smoothing_window},
                {"k_standard_errors", r.options.onset_k},
                {"persistence", L}}}};
  j["options"] = {{"q_s_strain", r.options.q_s_strain},
                  {"smoothing_window", r.options.smoothing_window},
                  {"peak_prominence", r.options.peak_prominence},
                  {"pt_tolerance", r.options.pt_tolerance},
                  {"liquefaction_ratio", r.options.liquefaction_ratio},
                  {"cs_window", r.options.cs_window},
                  {"onset_k", r.options.onset_k},
                  {"onset_persistence", L}};
  return j;
}

json to_json(const ExpFit& f) {
  return json{{"model", "y = a + b*exp(-c*Cu)"}, {"a", num(f.a)}, {"b", num(f.b)}, {"c", num(f.c)},
              {"r2", num(f.r2)}, {"rmse", num(f.rmse)}, {"n", f.n}, {"lm_status", f.lm_status}};
}

Expected<json> results_json(const TestCurve& c, const AnalysisOptions& o) {
  auto r = analyze(c, o);
  if (!r) return r.error();
  return to_json(*r);
}

std::string results_csv_header() {
  return "name,loading,cu,p0_kPa,e0,eps_a_max,q_s_kPa,q_s_status,q_peak_kPa,eps_a_peak,"
         "q_first_peak_kPa,eps_a_first_peak,pt_status,q_pt_kPa,p_pt_kPa,eps_a_pt,char_status,"
         "eps_a_char,q_char_kPa,M_cs,phi_cs_deg,e_cs,onset_status,eps_a_onset\n";
}

std::string results_csv_row(const TestResults& r) {
  auto k = [](double v) { return cell(v / 1e3); };
  const bool cs_ok = r.critical.valid && r.critical.stationary;  // else no critical state to report
  const double nan_v = std::numeric_limits<double>::quiet_NaN();
  const bool pt = r.pt.kind != PtKind::None;
  const bool ch = r.loading != Loading::Undrained && r.characteristic.kind != CharKind::None;
  std::string name = r.name;
  if (name.find_first_of(",\"\n") != std::string::npos) {
    std::string q = "\"";
    for (char ch2 : name) q += ch2 == '"' ? std::string("\"\"") : std::string(1, ch2);
    name = q + "\"";
  }
  return fmt::format(
      "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", name,
      to_string(r.loading), cell(r.cu), k(r.p0), cell(r.e0), cell(r.eps_a_max),
      r.q_s.reached ? k(r.q_s.q) : "", r.q_s.reached ? "found" : "not_reached", k(r.peak.q), cell(r.peak.eps_a),
      r.first_peak.found ? k(r.first_peak.point.q) : "", r.first_peak.found ? cell(r.first_peak.point.eps_a) : "",
      to_string(r.pt.kind), pt ? k(r.pt.point.q) : "", pt ? k(r.pt.point.p) : "", pt ? cell(r.pt.point.eps_a) : "",
      r.loading == Loading::Undrained ? "not_applicable" : std::string(to_string(r.characteristic.kind)),
      ch ? cell(r.characteristic.point.eps_a) : "", ch ? k(r.characteristic.point.q) : "", cell(cs_ok ? r.critical.M : nan_v),
      cell(cs_ok ? r.critical.phi_cs * 180.0 / M_PI : nan_v), cell(cs_ok ? r.critical.e_cs : nan_v), r.onset.found ? "found" : "none",
      r.onset.found ? cell(r.onset.eps_a) : "");
}

std::string d2w_csv(const TestResults& r) {
  std::string s = "eps_a,d2w_kPa,d2w_norm\n";
  for (std::size_t k = 0; k < r.d2w.d2w.size(); ++k)
    s += fmt::format("{:.9g},{:.9g},{:.9g}\n", r.d2w.eps_a[k], r.d2w.d2w[k] / 1e3, r.d2w.d2w_norm[k]);
  return s;
}

std::string results_table(const std::vector<TestResults>& rs) {
  auto f = [](double v, const char* spec) {
    return std::isfinite(v) ? fmt::format(fmt::runtime(spec), v) : std::string("-");
  };
  std::string s = fmt::format("{:<24} {:<5} {:>5} {:>8} {:>9} {:>7} {:>11} {:>9} {:>7} {:>6} {:>6} {:>9}\n", "test",
                              "type", "Cu", "q_s kPa", "q_pk kPa", "ea_pk%", "PT", "q_pt kPa", "ea_pt%", "M",
                              "phi_cs", "onset ea%");
  const double nan_v = std::numeric_limits<double>::quiet_NaN();
  for (const auto& r : rs) {
    const bool cs_ok = r.critical.valid && r.critical.stationary;
    std::string name = r.name.size() > 24 ? "…" + r.name.substr(r.name.size() - 22) : r.name;
    const bool pt = r.pt.kind == PtKind::Found || r.pt.kind == PtKind::NotReached || r.pt.kind == PtKind::Liquefied;
    s += fmt::format("{:<24} {:<5} {:>5} {:>8} {:>9} {:>7} {:>11} {:>9} {:>7} {:>6} {:>6} {:>9}\n", name,
                     to_string(r.loading), f(r.cu, "{:.3g}"), r.q_s.reached ? f(r.q_s.q / 1e3, "{:.1f}") : "n/r",
                     f(r.peak.q / 1e3, "{:.1f}"), f(r.peak.eps_a * 100, "{:.2f}"), to_string(r.pt.kind),
                     pt ? f(r.pt.point.q / 1e3, "{:.1f}") : "-", pt ? f(r.pt.point.eps_a * 100, "{:.2f}") : "-",
                     f(cs_ok ? r.critical.M : nan_v, "{:.3f}"), f(cs_ok ? r.critical.phi_cs * 180 / M_PI : nan_v, "{:.1f}"),
                     r.onset.found ? f(r.onset.eps_a * 100, "{:.2f}") : "never");
  }
  return s;
}

namespace {

// A number of the object: null (a value that does not exist) is NaN.
double number_at(const json& j, const char* key) {
  const json& v = j.at(key);
  return v.is_null() ? nan : v.get<double>();
}

StatePoint point_from(const json& j) {
  StatePoint p;
  p.eps_a = number_at(j, "eps_a");
  p.eps_v = j.contains("eps_v") ? number_at(j, "eps_v") : nan;
  p.q = number_at(j, "q_kPa") * 1e3;
  p.p = j.contains("p_kPa") ? number_at(j, "p_kPa") * 1e3 : nan;
  return p;
}

PtKind pt_kind_from(const std::string& s) {
  for (PtKind k : {PtKind::Found, PtKind::None, PtKind::Liquefied, PtKind::NotReached})
    if (to_string(k) == s) return k;
  throw std::invalid_argument("phase_transformation.status: unknown value '" + s + "'");
}

}  // namespace

Expected<TestResults> results_from_json(const json& j, std::string_view source) {
  TestResults r;
  try {
    if (j.at("schema").get<std::string>() != results_schema)
      return make_error("{}: results schema '{}', expected '{}'", source, j.at("schema").get<std::string>(),
                        results_schema);
    r.name = j.at("name").get<std::string>();
    r.loading = loading_from_string(j.at("loading").get<std::string>());
    r.cu = number_at(j, "cu");
    r.p0 = number_at(j, "p0_kPa") * 1e3;
    r.e0 = number_at(j, "e0");
    r.n_points = j.at("n_points").get<std::size_t>();
    r.eps_a_max = number_at(j, "eps_a_max");
    const json& o = j.at("options");
    r.options.q_s_strain = o.at("q_s_strain").get<double>();
    r.options.smoothing_window = o.at("smoothing_window").get<double>();
    r.options.peak_prominence = o.at("peak_prominence").get<double>();
    r.options.pt_tolerance = o.at("pt_tolerance").get<double>();
    r.options.liquefaction_ratio = o.at("liquefaction_ratio").get<double>();
    r.options.cs_window = o.at("cs_window").get<double>();
    r.options.onset_k = o.at("onset_k").get<double>();
    r.options.onset_persistence = o.at("onset_persistence").get<double>();

    const json& qs = j.at("q_s");
    r.q_s.reached = qs.at("status").get<std::string>() == "found";
    r.q_s.eps_a = number_at(qs, "eps_a");
    r.q_s.q = number_at(qs, "q_kPa") * 1e3;
    r.q_s.p = number_at(qs, "p_kPa") * 1e3;

    r.peak = point_from(j.at("peak"));
    r.peak.index = j.at("peak").at("status").get<std::string>() == "at_end" && r.n_points > 0 ? r.n_points - 1 : 0;
    const json& fp = j.at("first_local_peak");
    r.first_peak.found = fp.at("status").get<std::string>() == "found";
    if (r.first_peak.found) r.first_peak.point = point_from(fp);

    const json& pt = j.at("phase_transformation");
    r.pt.kind = pt_kind_from(pt.at("status").get<std::string>());
    if (r.pt.kind != PtKind::None) r.pt.point = point_from(pt);
    r.pt.p_min_ratio = number_at(pt, "p_min_over_p0");

    const json& ch = j.at("characteristic_state");
    const std::string chs = ch.at("status").get<std::string>();
    r.characteristic.kind = chs == "found" ? CharKind::Found : chs == "not_reached" ? CharKind::NotReached : CharKind::None;
    if (r.characteristic.kind != CharKind::None) r.characteristic.point = point_from(ch);

    const json& cs = j.at("critical_state");
    const std::string css = cs.at("status").get<std::string>();
    r.critical.valid = css != "too_few_points";
    r.critical.stationary = css == "found";
    // M_window and q_change_over_window came with the stationarity rule: an earlier record has
    // only M (its window was then always reported as the critical state).
    r.critical.M = cs.contains("M_window") ? number_at(cs, "M_window") : number_at(cs, "M");
    // φ_cs from M by the rule that made it (exact), not back from degrees.
    if (r.critical.valid) r.critical.phi_cs = friction_angle_from_M(r.critical.M);
    r.critical.e_cs = number_at(cs, "e_cs");  // written only for a critical state
    r.critical.q_change = cs.contains("q_change_over_window") ? number_at(cs, "q_change_over_window") : nan;
    r.critical.eps_from = number_at(cs, "eps_a_from");
    r.critical.eps_to = number_at(cs, "eps_a_to");
    r.critical.n = cs.at("n_points").get<std::size_t>();
    r.critical.dq_deps = number_at(cs, "dq_deps_a_kPa") * 1e3;
    r.critical.deps_v_deps = number_at(cs, "deps_v_deps_a");

    const json& on = j.at("instability_onset");
    r.onset.found = on.at("status").get<std::string>() == "found";
    r.onset.eps_a = number_at(on, "eps_a");
  } catch (const std::exception& e) {
    return make_error("{}: not a results object: {}", source, e.what());
  }
  return r;
}

}  // namespace grainlab::analysis
