#include "report/report.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include <fmt/format.h>

#include "analysis/critical_state_line.hpp"
#include "analysis/fit.hpp"
#include "analysis/results_json.hpp"
#include "core/output_dir.hpp"
#include "core/version.hpp"
#include "plot/figure.hpp"
#include "report/csl_figure.hpp"

namespace grainlab::report {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Run {
  fs::path dir;
  labdata::RunData data;
  analysis::TestResults res;
  std::string label;
};

// The kind of undrained response, from the phase transformation (min p′) of the test.
enum class Response { Liquefied, PhaseTransformation, Dilative, StillFalling, NotUndrained };
constexpr Response kResponses[] = {Response::Liquefied, Response::PhaseTransformation, Response::Dilative,
                                   Response::StillFalling};

Response response_of(const analysis::TestResults& r) {
  if (r.loading != analysis::Loading::Undrained) return Response::NotUndrained;
  switch (r.pt.kind) {
    case analysis::PtKind::Liquefied: return Response::Liquefied;
    case analysis::PtKind::Found: return Response::PhaseTransformation;
    case analysis::PtKind::None: return Response::Dilative;
    case analysis::PtKind::NotReached: return Response::StillFalling;
  }
  return Response::NotUndrained;
}
const char* response_name(Response k) {
  switch (k) {
    case Response::Liquefied: return "liquefied";
    case Response::PhaseTransformation: return "phase transformation";
    case Response::Dilative: return "dilative";
    case Response::StillFalling: return "p′ still falling at the end";
    case Response::NotUndrained: return "–";
  }
  return "–";
}
const char* response_color(Response k) {
  switch (k) {
    case Response::Liquefied: return "#d62728";
    case Response::PhaseTransformation: return "#ff7f0e";
    case Response::Dilative: return "#1f77b4";
    case Response::StillFalling: return "#8c564b";
    default: return "#7f7f7f";
  }
}

// A critical-state value, NaN (shown as "–") where the window is not stationary (no critical state).
double cs_value(const analysis::CriticalState& c, double v) {
  return c.valid && c.stationary ? v : std::numeric_limits<double>::quiet_NaN();
}

// A deviator stress for a label: kPa, or MPa above 10 MPa.
std::string stress_text(double q_pa) {
  return std::abs(q_pa) > 10e6 ? fmt::format("{:.3g} MPa", q_pa / 1e6) : fmt::format("{:.0f} kPa", q_pa / 1e3);
}

// Deviator stresses of a group of tests in one unit: "31/32/59 kPa", or MPa when one of them is
// above 10 MPa; "–" for a value the test does not have.
std::string stress_list(const std::vector<double>& q_pa) {
  double top = 0;
  for (double q : q_pa)
    if (std::isfinite(q)) top = std::max(top, std::abs(q));
  const bool mpa = top > 10e6;
  std::string s;
  for (std::size_t k = 0; k < q_pa.size(); ++k) {
    s += k ? "/" : "";
    s += !std::isfinite(q_pa[k]) ? std::string("–") : mpa ? fmt::format("{:.3g}", q_pa[k] / 1e6) : fmt::format("{:.0f}", q_pa[k] / 1e3);
  }
  return s + (mpa ? " MPa" : " kPa");
}

const json* at(const json& j, const char* ptr) {
  const json::json_pointer p(ptr);
  if (!j.is_object() || !j.contains(p) || j.at(p).is_null()) return nullptr;
  return &j.at(p);
}
double num_at(const json& j, const char* ptr) {
  const json* v = at(j, ptr);
  return v && v->is_number() ? v->get<double>() : analysis::nan;
}
// A setting of summary.json's numerics record by its name in schema /2; a record of schema /1
// had some under other names (dt_s, density_scaling, the law's keys at the top).
double numerics_at(const json& s, const std::string& key) {
  if (s.value("schema", "") == "grainlab.summary/1") {
    static const std::map<std::string, std::string> old = {{"time_step_s", "dt_s"},
                                                           {"density_scale", "density_scaling"},
                                                           {"particle_law/kn_N_per_m", "kn_N_per_m"},
                                                           {"particle_law/ks_N_per_m", "ks_N_per_m"},
                                                           {"particle_law/mu", "mu"}};
    const auto it = old.find(key);
    return num_at(s, ("/numerics/" + (it == old.end() ? key : it->second)).c_str());
  }
  return num_at(s, ("/numerics/" + key).c_str());
}
std::string str_at(const json& j, const char* ptr) {
  const json* v = at(j, ptr);
  if (!v) return {};
  return v->is_string() ? v->get<std::string>() : v->dump();
}

std::string esc(std::string_view s) { return plot::xml_escape(s); }
std::string fnum(double v, const char* spec) {
  return std::isfinite(v) ? fmt::format(fmt::runtime(spec), v) : std::string("–");
}

plot::Series line_of(std::string name, std::vector<double> x, std::vector<double> y,
                     plot::SeriesStyle style = plot::SeriesStyle::Line) {
  plot::Series s;
  s.name = std::move(name);
  s.x = std::move(x);
  s.y = std::move(y);
  s.style = style;
  return s;
}

std::vector<double> scaled(const std::vector<double>& v, double f) {
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) r[i] = v[i] * f;
  return r;
}

// Points and the fitted curve of y versus Cu.
void add_cu_series(plot::Figure& f, const std::vector<double>& x, const std::vector<double>& y, const std::string& name,
                   json& fit_out) {
  plot::Series pts;
  pts.name = name;
  pts.x = x;
  pts.y = y;
  pts.style = plot::SeriesStyle::Markers;
  f.series.push_back(pts);
  auto fit = analysis::fit_exponential(x, y);
  if (!fit) {
    fit_out = {{"status", fit.error().message}};
    return;
  }
  fit_out = analysis::to_json(*fit);
  const std::string verdict = analysis::fit_verdict(*fit, x);
  fit_out["status"] = verdict;
  // A fit that says nothing (too few gradings, no decay) is recorded but not drawn as a trend.
  if (verdict.rfind("not meaningful", 0) == 0) return;
  plot::Series line;
  line.name = fmt::format("fit: {:.3g} + {:.3g}·exp(−{:.3g}·Cu), R² = {:.3f}{}", fit->a, fit->b, fit->c, fit->r2,
                          verdict == "ok" ? "" : " (" + verdict + ")");
  line.dashed = true;
  const double lo = *std::min_element(x.begin(), x.end()), hi = *std::max_element(x.begin(), x.end());
  for (int k = 0; k <= 100; ++k) {
    const double c = lo + (hi - lo) * k / 100.0;
    line.x.push_back(c);
    line.y.push_back((*fit)(c));
  }
  f.series.push_back(line);
}

// The specimen's state as summary.json records it (/specimen/state, /specimen/size); NaN or empty
// where a summary (an older one) lacks it.
struct StateInfo {
  std::string asked;                 ///< the asked-for state, e.g. "D_r 0.42"
  std::string kind;                  ///< /specimen/state/target/kind
  double e0_target = analysis::nan, e0 = analysis::nan, d_r = analysis::nan, psi = analysis::nan;
  double box_over_d_max = analysis::nan, box_over_d50 = analysis::nan;
  std::optional<bool> representative;
  std::string rule;
  const json* csl = nullptr;         ///< /specimen/state/csl
};

StateInfo state_of(const Run& r) {
  const json& s = r.data.summary;
  StateInfo st;
  const std::string kind = st.kind = str_at(s, "/specimen/state/target/kind");
  const double v = num_at(s, "/specimen/state/target/value");
  if (!kind.empty() && std::isfinite(v)) {
    if (kind == "relative_density") st.asked = fmt::format("D_r {:g}", v);
    else if (kind == "state_parameter") st.asked = fmt::format("ψ {:+g}", v);
    else if (kind == "e0") st.asked = fmt::format("e0 {:g}", v);
    else st.asked = fmt::format("{} {:g}", kind, v);
  }
  st.e0_target = num_at(s, "/specimen/state/e0_target");
  st.e0 = num_at(s, "/specimen/state/e0");
  if (!std::isfinite(st.e0)) st.e0 = std::isfinite(r.res.e0) ? r.res.e0 : num_at(s, "/specimen/e0");
  st.d_r = num_at(s, "/specimen/state/D_r");
  st.psi = num_at(s, "/specimen/state/psi");
  st.box_over_d_max = num_at(s, "/specimen/size/box_over_d_max");
  st.box_over_d50 = num_at(s, "/specimen/size/box_over_d50");
  if (const json* b = at(s, "/specimen/size/representative"); b && b->is_boolean()) st.representative = b->get<bool>();
  st.rule = str_at(s, "/specimen/size/rule");
  if (const json* c = at(s, "/specimen/state/csl"); c && c->is_object()) st.csl = c;
  return st;
}

// A test of a study whose state was out of the preparation's reach (study.json status
// state_not_reached): where it was asked, for the state maps.
struct NotReached {
  std::string name;
  double cu = analysis::nan, d_r = analysis::nan, psi = analysis::nan;
};

std::vector<NotReached> states_not_reached(const fs::path& study_json) {
  std::vector<NotReached> out;
  std::ifstream i(study_json);
  if (!i) return out;
  json j;
  try {
    j = json::parse(i);
  } catch (const std::exception&) {
    return out;  // a damaged study.json only loses these markers; the runs are read on their own
  }
  if (!j.contains("tests") || !j["tests"].is_array()) return out;
  for (const json& t : j["tests"]) {
    if (!t.is_object() || t.value("status", "") != "state_not_reached") continue;
    NotReached n;
    n.name = t.value("name", "");
    n.cu = num_at(t, "/cu");
    const double e0 = num_at(t, "/state/e0_target");
    const double e_min = num_at(t, "/state/index_void_ratios/e_min"), e_max = num_at(t, "/state/index_void_ratios/e_max");
    if (e_max > e_min) n.d_r = (e_max - e0) / (e_max - e_min);
    n.psi = e0 - num_at(t, "/state/e_cs_at_p0");
    if (std::isfinite(n.cu)) out.push_back(n);
  }
  return out;
}

// The grading a test belongs to, as a file-name part: /study/grading, else its Cu.
std::string grading_key(const Run& r) {
  std::string g = str_at(r.data.summary, "/study/grading");
  if (g.empty()) g = std::isfinite(r.res.cu) ? fmt::format("cu{:g}", r.res.cu) : r.res.name;
  for (char& c : g)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  return g;
}

}  // namespace

Expected<std::vector<fs::path>> find_runs(const fs::path& input) {
  std::error_code ec;
  if (!fs::is_directory(input, ec)) return make_error("{}: not a folder (expected a run or study folder)", input.string());
  if (fs::exists(input / "history.csv")) return std::vector<fs::path>{input};
  std::vector<fs::path> runs;
  for (auto it = fs::recursive_directory_iterator(input, fs::directory_options::skip_permission_denied, ec);
       it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    if (it.depth() > 2) {
      it.disable_recursion_pending();
      continue;
    }
    if (!it->is_directory()) continue;
    // A study's cache (index void ratios, the critical state line's drained tests) holds no test
    // of the study; an unfinished grainlab run (a checkpoint or run.json, no summary.json) has a
    // partial history that would read as a short test.
    if (it->path().filename() == "cache") {
      it.disable_recursion_pending();
      continue;
    }
    if (fs::exists(it->path() / "history.csv")) {
      const bool unfinished = !fs::exists(it->path() / "summary.json") &&
                              (fs::exists(it->path() / "run.json") || fs::exists(it->path() / "shear.checkpoint") ||
                               fs::exists(it->path() / "shear.state"));
      if (!unfinished) runs.push_back(it->path());
      it.disable_recursion_pending();
    }
  }
  if (runs.empty()) return make_error("{}: no history.csv in it or in the folders below it", input.string());
  std::sort(runs.begin(), runs.end());
  return runs;
}

namespace {

// What every part of a report reads (the runs in report order, their states, the stress unit)
// and what the parts make (figures, fits, notes), so that each part is one function.
struct ReportContext {
  const ReportOptions& o;
  std::vector<Run> runs;
  std::vector<StateInfo> states;  // per run, in report order (points into runs[k].data.summary)
  std::vector<NotReached> not_reached;
  // Stresses in kPa, or in MPa when a test goes beyond 10 MPa (dilating dense specimens), so
  // that the axis reads 67 MPa rather than 67000 kPa.
  double stress_scale = 1e-3;
  const char* stress_unit = "kPa";
  std::vector<Figure> figs;
  json fits = json::object();
  ReportSummary out;

  void add(const char* file, const plot::Figure& f) { figs.push_back({file, f.title, plot::render_svg(f)}); }
  // Each test keeps one colour in every figure (its place in the report order), whichever
  // figures leave it out.
  plot::Series test_line(const Run& r, std::vector<double> x, std::vector<double> y) const {
    plot::Series s = line_of(r.label, std::move(x), std::move(y));
    s.color = plot::palette_color(static_cast<std::size_t>(&r - runs.data()));
    return s;
  }
};

// The runs of o.input, analysed, in report order, with their states and the stress unit.
Expected<void> load_runs(ReportContext& c) {
  const ReportOptions& o = c.o;
  auto& out = c.out;
  auto found = find_runs(o.input);
  if (!found) return found.error();
  std::vector<Run>& runs = c.runs;
  for (const auto& d : *found) {
    auto rd = labdata::read_run(d);
    if (!rd) return rd.error();
    auto res = analysis::analyze(rd->read.curve, o.analysis);
    if (!res) return make_error("{}: {}", d.string(), res.error().message);
    for (const auto& w : rd->read.warnings) out.warnings.push_back(w);
    Run r{d, std::move(*rd), std::move(*res), {}};
    const double cu = r.res.cu;
    r.label = std::isfinite(cu) ? fmt::format("{} (Cu = {:g}, {})", r.res.name, cu, analysis::to_string(r.res.loading))
                                : fmt::format("{} ({})", r.res.name, analysis::to_string(r.res.loading));
    runs.push_back(std::move(r));
  }
  // By /test/index (runs without one last), then by folder name (find_runs sorted them).
  auto order = [](const Run& r) {
    const double i = num_at(r.data.summary, "/test/index");
    return std::isfinite(i) ? i : std::numeric_limits<double>::infinity();
  };
  std::stable_sort(runs.begin(), runs.end(), [&](const Run& a, const Run& b) { return order(a) < order(b); });

  for (const auto& r : runs) c.states.push_back(state_of(r));
  c.not_reached = states_not_reached(o.input / "study.json");

  double stress_max = 0;
  for (const auto& r : runs)
    for (const auto* v : {&r.data.read.curve.q, &r.data.read.curve.p})
      for (double x : *v)
        if (std::isfinite(x)) stress_max = std::max(stress_max, std::abs(x));
  const bool mpa = stress_max > 10e6;
  c.stress_scale = mpa ? 1e-6 : 1e-3;
  c.stress_unit = mpa ? "MPa" : "kPa";
  return {};
}

// The analysis points on the curves, one legend entry per kind (black: they belong to no test).
struct Marks {
  plot::Series pt, peak, onset;
};

Marks marks_of(const ReportContext& c, bool on_q_p) {
  Marks m;
  m.pt = line_of("phase transformation", {}, {}, plot::SeriesStyle::Markers);
  m.peak = line_of("first peak", {}, {}, plot::SeriesStyle::Markers);
  m.onset = line_of("onset of d²W < 0", {}, {}, plot::SeriesStyle::Markers);
  m.pt.color = "#000000";
  m.peak.color = "#888888";
  m.onset.color = "#d40000";
  auto put = [&](plot::Series& s, double eps_a, double p, double q) {
    s.x.push_back(on_q_p ? p * c.stress_scale : eps_a * 100);
    s.y.push_back(q * c.stress_scale);
  };
  for (const auto& r : c.runs) {
    const auto& cv = r.data.read.curve;
    if (r.res.pt.kind == analysis::PtKind::Found) put(m.pt, r.res.pt.point.eps_a, r.res.pt.point.p, r.res.pt.point.q);
    if (r.res.first_peak.found)
      put(m.peak, r.res.first_peak.point.eps_a, r.res.first_peak.point.p, r.res.first_peak.point.q);
    if (r.res.onset.found) {  // the reading at (or just after) the onset's ε_a
      std::size_t i = 0;
      while (i + 1 < cv.size() && cv.eps_a[i] < r.res.onset.eps_a) ++i;
      if (i < cv.size()) put(m.onset, cv.eps_a[i], cv.p[i], cv.q[i]);
    }
  }
  return m;
}

void add_marks(plot::Figure& f, Marks m) {
  for (plot::Series* s : {&m.pt, &m.peak, &m.onset})
    if (!s->x.empty()) f.series.push_back(std::move(*s));
}

// The curves of every test: q–ε_a, q–p′, Δu–ε_a, ε_v–ε_a, d²W–ε_a.
void curve_figures(ReportContext& c) {
  const auto& runs = c.runs;
  auto& out = c.out;
  const double stress_scale = c.stress_scale;
  const char* stress_unit = c.stress_unit;
  {  // q–ε_a (study Figs. 5a, 6a, 11a, 12a)
    plot::Figure f;
    f.title = "Deviator stress versus axial strain";
    f.x.label = "axial strain ε_a [%]";
    f.y.label = fmt::format("deviator stress q [{}]", stress_unit);
    f.x.min = 0;
    for (const auto& r : runs)
      f.series.push_back(c.test_line(r, scaled(r.data.read.curve.eps_a, 100), scaled(r.data.read.curve.q, stress_scale)));
    add_marks(f, marks_of(c, false));
    c.add("q_eps.svg", f);
  }
  {  // q–p' (Figs. 5b, 6b, 12b)
    plot::Figure f;
    f.title = "Effective stress paths";
    f.x.label = fmt::format("mean effective stress p′ [{}]", stress_unit);
    f.y.label = fmt::format("deviator stress q [{}]", stress_unit);
    f.x.min = 0;
    for (const auto& r : runs)
      f.series.push_back(c.test_line(r, scaled(r.data.read.curve.p, stress_scale), scaled(r.data.read.curve.q, stress_scale)));
    add_marks(f, marks_of(c, true));
    c.add("q_p.svg", f);
  }
  {  // Δu–ε_a (undrained)
    plot::Figure f;
    f.title = "Excess pore pressure versus axial strain";
    f.x.label = "axial strain ε_a [%]";
    f.y.label = "excess pore pressure Δu [kPa]";
    for (const auto& r : runs) {
      if (r.res.loading != analysis::Loading::Undrained) continue;
      const auto& cv = r.data.read.curve;
      std::vector<double> du;
      if (!cv.du.empty()) du = scaled(cv.du, 1e-3);
      else  // Δu = p'0 − σ3' with σ3' = p' − q/3 (constant total cell pressure)
        for (std::size_t i = 0; i < cv.size(); ++i) du.push_back((cv.initial_p() - (cv.p[i] - cv.q[i] / 3)) / 1e3);
      f.series.push_back(c.test_line(r, scaled(cv.eps_a, 100), du));
    }
    if (f.series.empty()) out.skipped.push_back("du_eps.svg: no undrained test");
    else c.add("du_eps.svg", f);
  }
  {  // ε_v–ε_a (drained, Fig. 11c)
    plot::Figure f;
    f.title = "Volumetric strain versus axial strain (drained tests)";
    f.x.label = "axial strain ε_a [%]";
    f.y.label = "volumetric strain ε_v [%] (compression +)";
    for (const auto& r : runs)
      if (r.res.loading == analysis::Loading::Drained)
        f.series.push_back(c.test_line(r, scaled(r.data.read.curve.eps_a, 100), scaled(r.data.read.curve.eps_v, 100)));
    if (f.series.empty()) out.skipped.push_back("ev_eps.svg: no drained test");
    else c.add("ev_eps.svg", f);
  }
  {  // d²W–ε_a (Figs. 9, 13c): smoothed, per unit axial strain squared
    plot::Figure f;
    f.title = "Second-order work (smoothed) versus axial strain";
    f.x.label = "axial strain ε_a [%]";
    f.y.label = "d²W/dε_a² [MPa]";
    double lo = 0, hi = 0, wmin = 0;
    for (const auto& r : runs)
      for (double w : r.res.d2w.smoothed) wmin = std::min(wmin, w * 1e-6);
    // The initial stiffness dwarfs the part that matters (the sign change): when some test goes
    // negative, show a range around zero scaled on the most negative value (the rest is clipped).
    if (wmin < 0) {
      f.y.min = 1.5 * wmin;
      f.y.max = -4.0 * wmin;
    }
    for (const auto& r : runs) {
      f.series.push_back(c.test_line(r, scaled(r.data.read.curve.eps_a, 100), scaled(r.res.d2w.smoothed, 1e-6)));
      lo = std::min(lo, r.data.read.curve.eps_a.front() * 100);
      hi = std::max(hi, r.res.eps_a_max * 100);
    }
    plot::Series zero = line_of("", {lo, hi}, {0, 0});
    zero.color = "#888888";
    zero.dashed = true;
    zero.width = 1;
    f.series.push_back(zero);
    for (const auto& r : runs)
      if (r.res.onset.found) {
        plot::Series m = line_of("", {r.res.onset.eps_a * 100}, {0.0}, plot::SeriesStyle::Markers);
        m.color = "#d62728";
        f.series.push_back(m);
      }
    c.add("d2w_eps.svg", f);
  }
}

// Results against Cu (q_s, q_pt, the index void ratios) with their fits, and the grading curves.
}  // namespace

std::string sweep_group(const json& sweep) {
  if (!sweep.is_object()) return "";
  std::string label;
  for (const auto& [k, v] : sweep.items()) {
    const std::string leaf = k.substr(k.rfind('.') + 1);
    if (leaf == "cu" || leaf == "loading") continue;  // the x axis; the figure's are undrained
    label += (label.empty() ? "" : ", ") + k + " = " +
             (v.is_string() ? v.get<std::string>() : v.is_number() ? fmt::format("{:g}", v.get<double>()) : v.dump());
  }
  return label;
}

namespace {

void cu_figures(ReportContext& c) {
  const auto& runs = c.runs;
  auto& out = c.out;
  json& fits = c.fits;
  {  // q_s and q_pt versus Cu (Figs. 7, 8, 13a-b); a sweep's tests one series and fit per group
    struct Points {
      std::vector<double> xs, ys, xp, yp;
    };
    std::map<std::string, Points> groups;
    for (const auto& r : runs) {
      if (!std::isfinite(r.res.cu) || r.res.loading == analysis::Loading::Drained) continue;
      const json* sw = at(r.data.summary, "/study/sweep");
      Points& g = groups[sw ? sweep_group(*sw) : std::string()];
      if (r.res.q_s.reached) g.xs.push_back(r.res.cu), g.ys.push_back(r.res.q_s.q / 1e3);
      if (r.res.pt.kind == analysis::PtKind::Found || r.res.pt.kind == analysis::PtKind::Liquefied)
        g.xp.push_back(r.res.cu), g.yp.push_back(r.res.pt.point.q / 1e3);
    }
    const bool one = groups.size() <= 1 && (groups.empty() || groups.begin()->first.empty());
    for (auto [file, what, x, y, key] :
         {std::tuple{"qs_cu.svg", "undrained shear strength q_s [kPa]", &Points::xs, &Points::ys, "q_s_kPa"},
          std::tuple{"qpt_cu.svg", "phase-transformation deviator q_pt [kPa]", &Points::xp, &Points::yp, "q_pt_kPa"}}) {
      plot::Figure f;
      f.title = fmt::format("{} versus Cu", what);
      f.x.label = "coefficient of uniformity Cu [-]";
      f.y.label = what;
      for (auto& [label, g] : groups) {
        if ((g.*x).empty()) continue;
        add_cu_series(f, g.*x, g.*y, one ? "DEM tests" : label, one ? fits[key] : fits[key][label]);
      }
      if (f.series.empty()) {
        out.skipped.push_back(fmt::format("{}: no undrained test with Cu and this result", file));
        continue;
      }
      c.add(file, f);
    }
  }
  {  // grading curves (Fig. 1)
    plot::Figure f;
    f.title = "Grading curves";
    f.x.label = "particle diameter d [mm]";
    f.x.scale = plot::Scale::Log10;
    f.y.label = "passing by mass [%]";
    f.y.min = 0;
    f.y.max = 100;
    std::set<std::string> seen;
    for (const auto& r : runs) {
      const json* d = at(r.data.summary, "/specimen/grading/curve/d_mm");
      const json* p = at(r.data.summary, "/specimen/grading/curve/passing");
      if (!d || !p || !d->is_array() || !p->is_array() || d->size() != p->size()) continue;
      plot::Series s;
      s.name = std::isfinite(r.res.cu) ? fmt::format("Cu = {:g}", r.res.cu) : r.res.name;
      if (!seen.insert(s.name).second) continue;
      for (std::size_t k = 0; k < d->size(); ++k)
        if ((*d)[k].is_number() && (*p)[k].is_number())
          s.x.push_back((*d)[k].get<double>()), s.y.push_back((*p)[k].get<double>() * 100);
      s.style = plot::SeriesStyle::LineMarkers;
      f.series.push_back(s);
    }
    if (f.series.empty()) out.skipped.push_back("grading.svg: no summary.json has /specimen/grading/curve");
    else c.add("grading.svg", f);
  }
  {  // e_max, e_min versus Cu (Fig. 4)
    std::map<double, std::pair<double, double>> by_cu;
    for (const auto& r : runs) {
      const double a = num_at(r.data.summary, "/specimen/e_max"), b = num_at(r.data.summary, "/specimen/e_min");
      if (std::isfinite(r.res.cu) && std::isfinite(a) && std::isfinite(b)) by_cu[r.res.cu] = {a, b};
    }
    if (by_cu.empty()) {
      out.skipped.push_back("emax_emin_cu.svg: no summary.json has /specimen/e_max and /specimen/e_min");
    } else {
      plot::Figure f;
      f.title = "Index void ratios versus Cu";
      f.x.label = "coefficient of uniformity Cu [-]";
      f.y.label = "void ratio e [-]";
      std::vector<double> x, a, b;
      for (const auto& [cu, v] : by_cu) x.push_back(cu), a.push_back(v.first), b.push_back(v.second);
      add_cu_series(f, x, a, "e_max", fits["e_max"]);
      add_cu_series(f, x, b, "e_min", fits["e_min"]);
      c.add("emax_emin_cu.svg", f);
    }
  }
}

// A point of a state map: a test's Cu and state, its kind of response and its results.
struct MapPoint {
  double cu, y;
  Response kind;
  const analysis::TestResults* r;
};

// The extent of a map's points, widened point by point (NaN until the first).
struct MapExtent {
  double cu_lo = analysis::nan, cu_hi = analysis::nan, y_lo = analysis::nan, y_hi = analysis::nan;
  void add(double cu, double y) {
    cu_lo = std::isfinite(cu_lo) ? std::min(cu_lo, cu) : cu;
    cu_hi = std::isfinite(cu_hi) ? std::max(cu_hi, cu) : cu;
    y_lo = std::isfinite(y_lo) ? std::min(y_lo, y) : y;
    y_hi = std::isfinite(y_hi) ? std::max(y_hi, y) : y;
  }
};

// Tests at one grading and state (seeds of one level of a sweep) form a group: their markers
// stand side by side, ordered by kind, and one label lists their q_pt and q_s, so that three
// seeds read as three markers and one line of text rather than a pile. One level: Cu within 2 %
// (the realised Cu of a sampled grading differs a little from seed to seed) and a state within
// `same_y` (the spread of the realised states of seeds asked for one value).
std::vector<std::vector<MapPoint>> group_map_points(std::vector<MapPoint> points, double same_y) {
  // By Cu rounded to 1 % (the grouping tolerance), then by state.
  std::stable_sort(points.begin(), points.end(), [](const MapPoint& a, const MapPoint& b) {
    const double ka = std::round(100 * std::log(a.cu)), kb = std::round(100 * std::log(b.cu));
    return ka != kb ? ka < kb : a.y < b.y;
  });
  std::vector<std::vector<MapPoint>> groups;
  for (const MapPoint& pt : points) {
    if (!groups.empty() && std::abs(pt.cu - groups.back().front().cu) <= 0.02 * groups.back().front().cu &&
        std::abs(pt.y - groups.back().front().y) <= same_y)
      groups.back().push_back(pt);
    else
      groups.push_back({pt});
  }
  for (auto& g : groups)
    std::stable_sort(g.begin(), g.end(), [](const MapPoint& a, const MapPoint& b) { return a.kind < b.kind; });
  return groups;
}

// The groups' markers (one series per kind of response, `step` apart within a group) and labels.
void draw_map_groups(plot::Figure& f, const std::vector<std::vector<MapPoint>>& groups, double step, MapExtent& ext) {
  std::map<Response, plot::Series> by_kind;
  for (const auto& g : groups) {
    std::vector<double> q_pt, q_s;
    double y_sum = 0;
    for (std::size_t k = 0; k < g.size(); ++k) {
      const MapPoint& pt = g[k];
      auto [it, fresh] = by_kind.try_emplace(pt.kind, line_of(response_name(pt.kind), {}, {}, plot::SeriesStyle::Markers));
      if (fresh) it->second.color = response_color(pt.kind);
      const double x = g.front().cu + (static_cast<double>(k) - 0.5 * static_cast<double>(g.size() - 1)) * step;
      it->second.x.push_back(x);
      it->second.y.push_back(pt.y);
      ext.add(x, pt.y);
      y_sum += pt.y;
      const auto& r = *pt.r;
      q_s.push_back(r.q_s.reached ? r.q_s.q : analysis::nan);
      q_pt.push_back(r.pt.kind == analysis::PtKind::Found ? r.pt.point.q : analysis::nan);
    }
    const double x_end = g.front().cu + 0.5 * static_cast<double>(g.size() - 1) * step;
    if (g.size() == 1) {  // one test: its own values, in its kind's colour
      const auto& r = *g.front().r;
      std::string text = r.q_s.reached ? "q_s " + stress_text(r.q_s.q) : "q_s not reached";
      if (r.pt.kind == analysis::PtKind::Found) text += ", q_pt " + stress_text(r.pt.point.q);
      f.labels.push_back({x_end, g.front().y, text, response_color(g.front().kind)});
    } else {
      f.labels.push_back({x_end, y_sum / static_cast<double>(g.size()),
                          fmt::format("{} tests: q_pt {}; q_s {}", g.size(), stress_list(q_pt), stress_list(q_s)),
                          "#333333"});
    }
  }
  for (Response kind : kResponses)
    if (auto it = by_kind.find(kind); it != by_kind.end()) f.series.push_back(std::move(it->second));
}

// One state map (D_r or ψ, `member` of StateInfo, against Cu): one marker per undrained test,
// coloured by its kind of response, labelled with q_s (and q_pt where found), and the states
// asked for but out of the preparation's reach where they were asked.
void state_map_figure(ReportContext& c, const char* file, const char* what, double StateInfo::*member,
                      const char* skip) {
  const bool psi = member == &StateInfo::psi;
  plot::Figure f;
  f.title = fmt::format("{} versus Cu: kind of undrained response", what);
  f.x.label = "coefficient of uniformity Cu [-]";
  f.y.label = what;
  f.width_px = 880;  // room for a group's label to the right of its markers
  f.height_px = 520;
  std::vector<MapPoint> points;
  for (std::size_t k = 0; k < c.runs.size(); ++k) {
    const auto& r = c.runs[k].res;
    const double y = c.states[k].*member;
    const Response kind = response_of(r);
    if (kind == Response::NotUndrained || !std::isfinite(r.cu) || !std::isfinite(y)) continue;
    points.push_back({r.cu, y, kind, &r});
  }
  MapExtent all, ext;
  for (const MapPoint& pt : points) all.add(pt.cu, pt.y);
  const double step = 0.012 * (all.cu_hi > all.cu_lo ? all.cu_hi - all.cu_lo : 0.2 * all.cu_lo);  // within a group
  draw_map_groups(f, group_map_points(points, psi ? 0.002 : 0.01), step, ext);
  plot::Series asked = line_of("state not reached (asked)", {}, {}, plot::SeriesStyle::Markers);
  asked.color = "#7f7f7f";
  for (const NotReached& n : c.not_reached) {
    const double y = psi ? n.psi : n.d_r;
    if (!std::isfinite(y)) continue;
    asked.x.push_back(n.cu);
    asked.y.push_back(y);
    ext.add(n.cu, y);
  }
  if (!asked.x.empty()) {
    f.labels.push_back({asked.x.front(), asked.y.front(), "not reached", asked.color});
    f.series.push_back(std::move(asked));
  }
  if (f.series.empty()) {
    c.out.skipped.push_back(fmt::format("{}: {}", file, skip));
    return;
  }
  // Ranges with room around the points (none sits on the frame) and, to the right and above,
  // for their labels. D_r spans at least [0, 1]; ψ includes 0.
  const double sx = ext.cu_hi > ext.cu_lo ? ext.cu_hi - ext.cu_lo : 0.2 * ext.cu_lo;
  f.x.min = std::max(0.0, ext.cu_lo - 0.08 * sx);
  f.x.max = ext.cu_hi + 0.3 * sx;
  const double lo = std::min(0.0, ext.y_lo), hi = std::max(psi ? 0.0 : 1.0, ext.y_hi);
  const double sy = hi > lo ? hi - lo : 0.1;
  f.y.min = lo - 0.06 * sy;
  f.y.max = hi + 0.12 * sy;
  if (psi) {  // ψ = 0: the critical state line itself
    plot::Series zero = line_of("ψ = 0 (on the critical state line)", {*f.x.min, *f.x.max}, {0, 0});
    zero.color = "#888888";
    zero.dashed = true;
    zero.width = 1;
    f.series.push_back(zero);
  }
  c.add(file, f);
}

// State maps: D_r and ψ against Cu. With a D_r sweep over several gradings they show where the
// response turns from contractive to dilative.
void state_map_figures(ReportContext& c) {
  state_map_figure(c, "state_cu.svg", "relative density D_r [-]", &StateInfo::d_r,
                   "no undrained test has a relative density (no index void ratios in its state record)");
  state_map_figure(c, "psi_cu.svg", "state parameter ψ [-]", &StateInfo::psi,
                   "no test has a state parameter (no critical state line)");
}

// The critical state line of each grading whose tests' state records carry one, with the
// tests' e–p′ paths and their specimens at (p′0, e0): ψ is their distance from the line.
void csl_figures(ReportContext& c) {
  const auto& runs = c.runs;
  auto& out = c.out;
  const auto& states = c.states;
  std::map<std::string, std::vector<std::size_t>> by_grading;
  for (std::size_t k = 0; k < runs.size(); ++k)
    if (states[k].csl) by_grading[grading_key(runs[k])].push_back(k);
  if (by_grading.empty()) out.skipped.push_back("csl_<grading>.svg: no summary.json has /specimen/state/csl");
  for (const auto& [g, members] : by_grading) {
    const std::string file = fmt::format("csl_{}.svg", g);
    const json& cj = *states[members.front()].csl;
    auto fit = analysis::parse_csl_json(cj, runs[members.front()].dir.string());
    if (!fit) {
      out.skipped.push_back(fmt::format("{}: {}", file, fit.error().message));
      continue;
    }
    std::vector<analysis::CslPoint> points;
    if (cj.contains("points")) {
      auto pts = analysis::parse_csl_points(cj, runs[members.front()].dir.string());
      if (pts) points = std::move(*pts);
      else out.warnings.push_back(pts.error().message);
    }
    std::vector<CslPath> paths;
    std::vector<analysis::CslPoint> specimens;
    for (std::size_t k : members) {
      if (*states[k].csl != cj)
        out.warnings.push_back(fmt::format("{}: its critical state line differs from that of {} (same grading '{}'); "
                                           "{} draws the latter",
                                           runs[k].dir.string(), runs[members.front()].dir.string(), g, file));
      auto path = csl_path(runs[k].data.read.curve);
      if (path) {
        path->label = runs[k].res.name;
        paths.push_back(std::move(*path));
      }
      if (std::isfinite(states[k].e0) && std::isfinite(runs[k].res.p0) && runs[k].res.p0 > 0)
        specimens.push_back({.p = runs[k].res.p0, .e = states[k].e0, .label = runs[k].res.name, .stationary = {}});
    }
    c.add(file.c_str(), csl_figure(fmt::format("Critical state line of grading {}: specimens and their ψ", g), paths,
                                 points, *fit, specimens));
  }
}

// The page head and the source line.
std::string html_head(const ReportContext& c) {
  const auto& runs = c.runs;
  const ReportOptions& o = c.o;
  std::string html;
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>grainlab report</title>\n";
  html += "<style>body{font-family:sans-serif;margin:1.5em;max-width:1400px}table{border-collapse:collapse;margin:0.5em 0 1.5em}"
          "td,th{border:1px solid #bbb;padding:3px 7px;text-align:right;font-size:0.9em}th{background:#eee}"
          "td.l,th.l{text-align:left}figure{display:inline-block;margin:0.5em;vertical-align:top}"
          "figcaption{font-size:0.9em;color:#444}.note{color:#555;font-size:0.9em}</style>\n</head>\n<body>\n";
  html += fmt::format("<h1>grainlab report</h1>\n<p class=\"note\">Source: {} — {} test(s). grainlab {} ({}). "
                      "Compression positive; q_s = q at ε_a = {:g} %.</p>\n",
                      esc(o.input.string()), runs.size(), esc(version_string), esc(git_revision),
                      o.analysis.q_s_strain * 100);
  return html;
}

// The tests as run (the study's Table 2): specimen, state, size, loading and the results of interest.
std::string html_tests_table(const ReportContext& c) {
  const auto& runs = c.runs;
  const auto& states = c.states;
  std::string html;
  html += "<h2>Tests as run (the study's Table 2)</h2>\n<table id=\"table2\">\n<tr><th>test</th><th>Cu</th><th>box edges [mm]</th>"
          "<th>spheres</th><th>box/d_max</th><th>p′0 [kPa]</th><th>asked-for state</th><th>e0</th><th>D_r</th><th>ψ</th>"
          "<th>d50 [mm]</th><th>Z</th><th>loading</th><th>wall time [s]</th>"
          "<th>q_s [kPa]</th><th>q_pt [kPa]</th><th>first peak q [kPa]</th><th>ε_a at instability onset [%]</th>"
          "<th>undrained response</th></tr>\n";
  std::set<std::string> size_rules;  // of the specimens below the size rule
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const Run& r = runs[k];
    const StateInfo& st = states[k];
    const json& s = r.data.summary;
    std::string box = "–";
    if (const json* b = at(s, "/specimen/box_mm"); b && b->is_array() && b->size() == 3 && (*b)[0].is_number())
      box = fmt::format("{:.3g}×{:.3g}×{:.3g}", (*b)[0].get<double>(), (*b)[1].get<double>(), (*b)[2].get<double>());
    double z = num_at(s, "/specimen/z0");
    if (!std::isfinite(z) && r.data.columns.count("z")) z = r.data.columns.at("z").front();
    const bool pt = r.res.pt.kind == analysis::PtKind::Found || r.res.pt.kind == analysis::PtKind::Liquefied;
    // box/d_max, marked when the specimen is below the size rule (box/d50 in the cell's title).
    std::string size_cell = "<td>" + fnum(st.box_over_d_max, "{:.1f}") + "</td>";
    if (std::isfinite(st.box_over_d_max)) {
      const bool below = st.representative && !*st.representative;
      if (below) size_rules.insert(st.rule.empty() ? std::string("the size rule") : st.rule);
      size_cell = fmt::format("<td class=\"{}\" title=\"box/d50 = {}\">{}{}</td>", below ? "size below" : "size",
                              fnum(st.box_over_d50, "{:.1f}"), fnum(st.box_over_d_max, "{:.1f}"), below ? " *" : "");
    }
    std::string asked = st.asked.empty() ? "–" : esc(st.asked);
    if (!st.asked.empty() && st.kind != "e0" && std::isfinite(st.e0_target)) asked += fmt::format(" (e0 {:.3f})", st.e0_target);
    html += fmt::format(
        "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td>{}<td>{}</td><td class=\"l\">{}</td><td>{}</td>"
        "<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
        "<td class=\"l\">{}</td></tr>\n",
        esc(r.res.name), fnum(r.res.cu, "{:g}"), box, fnum(num_at(s, "/specimen/n_spheres"), "{:.0f}"), size_cell,
        fnum(r.res.p0 / 1e3, "{:.1f}"), asked, fnum(st.e0, "{:.3f}"), fnum(st.d_r, "{:.3f}"), fnum(st.psi, "{:+.3f}"),
        fnum(num_at(s, "/specimen/grading/d50_mm"), "{:.3f}"), fnum(z, "{:.2f}"), analysis::to_string(r.res.loading),
        fnum(num_at(s, "/wall_time_s"), "{:.0f}"), r.res.q_s.reached ? fnum(r.res.q_s.q / 1e3, "{:.1f}") : "not reached",
        pt ? fnum(r.res.pt.point.q / 1e3, "{:.1f}") : std::string(analysis::to_string(r.res.pt.kind)),
        r.res.first_peak.found ? fnum(r.res.first_peak.point.q / 1e3, "{:.1f}") : "none",
        r.res.onset.found ? fnum(r.res.onset.eps_a * 100, "{:.2f}") : "never", response_name(response_of(r.res)));
  }
  html += "</table>\n";
  if (!size_rules.empty()) {
    html += "<p class=\"note\" id=\"size-rule\">* below the size rule (";
    bool first = true;
    for (const auto& rule : size_rules) html += (first ? "" : "; ") + esc(rule), first = false;
    html += "): the specimen may be too small to be representative.</p>\n";
  }
  return html;
}

// The results of SPEC §8, one row per test.
std::string html_results_table(const ReportContext& c) {
  const auto& runs = c.runs;
  std::string html;
  html += "<h2>Results (SPEC §8)</h2>\n<table id=\"results\">\n<tr><th>test</th><th>q peak [kPa]</th><th>ε_a peak [%]</th>"
          "<th>first local peak [kPa] at ε_a [%]</th><th>phase transformation</th><th>p′_pt [kPa]</th><th>ε_a,pt [%]</th>"
          "<th>characteristic state ε_a [%]</th><th>M</th><th>φ_cs [°]</th><th>e_cs</th><th>max inertial number</th></tr>\n";
  for (const auto& r : runs) {
    const bool pt = r.res.pt.kind != analysis::PtKind::None;
    const bool ch = r.res.loading != analysis::Loading::Undrained && r.res.characteristic.kind == analysis::CharKind::Found;
    html += fmt::format(
        "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
        "<td>{}</td><td>{}</td><td>{}</td></tr>\n",
        esc(r.res.name), fnum(r.res.peak.q / 1e3, "{:.1f}"), fnum(r.res.peak.eps_a * 100, "{:.2f}"),
        r.res.first_peak.found ? fmt::format("{:.1f} at {:.2f}", r.res.first_peak.point.q / 1e3, r.res.first_peak.point.eps_a * 100)
                               : "none",
        analysis::to_string(r.res.pt.kind), pt ? fnum(r.res.pt.point.p / 1e3, "{:.1f}") : "–",
        pt ? fnum(r.res.pt.point.eps_a * 100, "{:.2f}") : "–",
        ch ? fnum(r.res.characteristic.point.eps_a * 100, "{:.2f}")
           : (r.res.loading == analysis::Loading::Undrained ? "n/a" : std::string(analysis::to_string(r.res.characteristic.kind))),
        fnum(cs_value(r.res.critical, r.res.critical.M), "{:.3f}"), fnum(cs_value(r.res.critical, r.res.critical.phi_cs * 180 / M_PI), "{:.1f}"),
        fnum(cs_value(r.res.critical, r.res.critical.e_cs), "{:.3f}"),
        fnum(num_at(r.data.summary, "/numerics/max_inertial_number"), "{:.2e}"));
  }
  html += "</table>\n";
  return html;
}

// The fits across gradings, the figures inline, and what was not drawn.
std::string html_fits_and_figures(const ReportContext& c) {
  std::string html;
  html += "<h2>Fits across gradings: y = a + b·exp(−c·Cu)</h2>\n<table id=\"fits\">\n"
          "<tr><th class=\"l\">quantity</th><th>a</th><th>b</th><th>c</th><th>R²</th><th>n</th><th class=\"l\">status</th></tr>\n";
  auto row = [&](const std::string& k, const json& f) {
    const bool ok = f.value("status", "") == "ok";
    html += fmt::format("<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td></tr>\n",
                        esc(k), ok ? fnum(f["a"].get<double>(), "{:.4g}") : "–", ok ? fnum(f["b"].get<double>(), "{:.4g}") : "–",
                        ok ? fnum(f["c"].get<double>(), "{:.4g}") : "–", ok ? fnum(f["r2"].get<double>(), "{:.4f}") : "–",
                        ok ? std::to_string(f["n"].get<std::size_t>()) : "–", esc(f.value("status", "")));
  };
  for (const auto& [k, f] : c.fits.items()) {
    if (f.contains("status")) row(k, f);
    else  // a sweep's fits, one per group
      for (const auto& [group, g] : f.items()) row(fmt::format("{} [{}]", k, group), g);
  }
  html += "</table>\n<h2>Figures</h2>\n";
  for (const auto& f : c.figs) {
    std::string svg = f.svg;
    if (svg.rfind("<?xml", 0) == 0) svg = svg.substr(svg.find("?>") + 2);
    html += fmt::format("<figure id=\"fig-{}\" data-file=\"{}\">\n{}\n<figcaption>{} ({})</figcaption>\n</figure>\n",
                        esc(fs::path(f.file).stem().string()), esc(f.file), svg, esc(f.title), esc(f.file));
  }
  if (!c.out.skipped.empty()) {
    html += "<p class=\"note\">Not drawn:</p>\n<ul class=\"note\">\n";
    for (const auto& s : c.out.skipped) html += "<li>" + esc(s) + "</li>\n";
    html += "</ul>\n";
  }
  return html;
}

// Provenance per test, and the readers' warnings.
std::string html_provenance(const ReportContext& c) {
  const auto& runs = c.runs;
  std::string html;
  html += "<h2>Provenance</h2>\n<table id=\"provenance\">\n<tr><th class=\"l\">test</th><th class=\"l\">folder</th>"
          "<th class=\"l\">version</th><th class=\"l\">git revision</th><th class=\"l\">started (UTC)</th><th>seed</th>"
          "<th>Δt [s]</th><th>damping</th><th>k_n [N/m]</th><th>k_s [N/m]</th><th>μ</th><th>density scaling</th></tr>\n";
  for (const auto& r : runs) {
    const json& s = r.data.summary;
    html += fmt::format(
        "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td class=\"l\">{}</td><td class=\"l\">{}</td><td class=\"l\">{}</td>"
        "<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
        esc(r.res.name), esc(r.dir.string()), esc(str_at(s, "/provenance/version")), esc(str_at(s, "/provenance/git_revision")),
        esc(str_at(s, "/provenance/started_utc")), esc(str_at(s, "/numerics/seed")),
        fnum(numerics_at(s, "time_step_s"), "{:.3e}"), fnum(numerics_at(s, "damping"), "{:g}"),
        fnum(numerics_at(s, "particle_law/kn_N_per_m"), "{:.3g}"), fnum(numerics_at(s, "particle_law/ks_N_per_m"), "{:.3g}"),
        fnum(numerics_at(s, "particle_law/mu"), "{:g}"), fnum(numerics_at(s, "density_scale"), "{:g}"));
  }
  html += "</table>\n";
  if (!c.out.warnings.empty()) {
    html += "<h2>Reader warnings</h2>\n<ul class=\"note\">\n";
    for (const auto& w : c.out.warnings) html += "<li>" + esc(w) + "</li>\n";
    html += "</ul>\n";
  }
  return html;
}

// results.json, results.csv, the figures (and PNGs) and report.html into a fresh folder.
Expected<void> write_outputs(ReportContext& c, const std::string& html) {
  const ReportOptions& o = c.o;
  const auto& runs = c.runs;
  const auto& states = c.states;
  const auto& figs = c.figs;
  auto& out = c.out;
  fs::path dir = o.out_dir.empty() ? unused_path(o.input / "report") : o.out_dir;
  std::vector<std::string> files = {"report.html", "results.json", "results.csv"};
  for (const auto& f : figs) files.push_back(f.file);
  if (o.png) {
    if (std::system("command -v rsvg-convert >/dev/null 2>&1") != 0)
      return make_error("PNG figures need rsvg-convert (Debian package librsvg2-bin); it is not installed");
    for (const auto& f : figs) files.push_back(fs::path(f.file).replace_extension(".png").string());
  }
  auto prepared = prepare_output_dir(dir, files);
  if (!prepared) return prepared.error();
  json rj = {{"schema", "grainlab.report/1"}, {"tests", json::array()}, {"fits", c.fits}};
  std::string csv = analysis::results_csv_header();
  auto num_or_null = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const Run& r = runs[k];
    const StateInfo& st = states[k];
    json t = analysis::to_json(r.res);
    // The specimen's state as the report shows it (null where the summary does not say).
    t["specimen_state"] = {
        {"asked", st.asked.empty() ? json(nullptr) : json(st.asked)}, {"e0", num_or_null(st.e0)},
        {"D_r", num_or_null(st.d_r)}, {"psi", num_or_null(st.psi)}, {"box_over_d_max", num_or_null(st.box_over_d_max)},
        {"representative", st.representative ? json(*st.representative) : json(nullptr)},
        {"undrained_response", response_of(r.res) == Response::NotUndrained ? json(nullptr)
                                                                              : json(response_name(response_of(r.res)))}};
    rj["tests"].push_back(std::move(t));
    csv += analysis::results_csv_row(r.res);
    out.runs.push_back(r.dir.string());
  }
  auto quoted = [](const fs::path& p) {
    std::string q = "'";
    for (char ch : p.string()) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return q + "'";
  };
  for (const auto& f : figs) {
    if (auto w = write_text_file_atomic(dir / f.file, f.svg); !w) return w.error();
    out.figures.push_back(f.file);
    if (o.png) {
      const fs::path png = dir / fs::path(f.file).replace_extension(".png");
      const std::string cmd =
          fmt::format("rsvg-convert -f png -b white -o {} {} 2>&1", quoted(png), quoted(dir / f.file));
      if (std::system(cmd.c_str()) != 0 || !fs::exists(png))
        return make_error("rsvg-convert failed to write '{}'", png.string());
      out.figures.push_back(png.filename().string());
    }
  }
  if (auto w = write_text_file_atomic(dir / "results.json", rj.dump(2) + "\n"); !w) return w.error();
  if (auto w = write_text_file_atomic(dir / "results.csv", csv); !w) return w.error();
  if (auto w = write_text_file_atomic(dir / "report.html", html); !w) return w.error();
  out.dir = dir;
  return {};
}

}  // namespace

Expected<ReportSummary> write_report(const ReportOptions& o) {
  ReportContext c{o, {}, {}, {}, 1e-3, "kPa", {}, json::object(), {}};
  if (auto r = load_runs(c); !r) return r.error();
  curve_figures(c);
  cu_figures(c);
  state_map_figures(c);
  csl_figures(c);
  const std::string html = html_head(c) + html_tests_table(c) + html_results_table(c) + html_fits_and_figures(c) +
                           html_provenance(c) + "</body>\n</html>\n";
  if (auto r = write_outputs(c, html); !r) return r.error();
  return c.out;
}

}  // namespace grainlab::report
