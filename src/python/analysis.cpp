// Analysis: grainlab.analyze on a file (labdata::read_test + labdata::analyze_run, the code of
// `grainlab analyze`) and grainlab.analyze_curve on arrays (analysis::results_json, what a run
// writes under "results" in summary.json).
#include <cmath>

#include <fmt/core.h>

#include "analysis/results_json.hpp"
#include "labdata/analyze_run.hpp"
#include "labdata/history.hpp"
#include "python/common.hpp"

namespace grainlab::python {
namespace {

analysis::AnalysisOptions options(double q_s_strain, double window, double onset_k, double cs_window) {
  analysis::AnalysisOptions o;
  o.q_s_strain = q_s_strain;
  o.smoothing_window = window;
  o.onset_k = onset_k;
  o.cs_window = cs_window;
  return o;
}

analysis::Loading loading_of(const std::optional<std::string>& s) {
  if (!s) return analysis::Loading::Unknown;
  const auto l = analysis::loading_from_string(*s);
  if (l == analysis::Loading::Unknown) throw Error(fmt::format("loading: expected CIDC or CIUC, got '{}'", *s));
  return l;
}

py::object analyze_file(const py::object& path, const std::vector<std::string>& maps, const std::optional<std::string>& loading,
                        std::optional<double> cu, double q_s_strain, double window, double onset_k, double cs_window) {
  const std::string file = as_path(path).string();
  labdata::InputOptions in;
  for (const auto& kv : maps) {  // as --map KEY=COLUMN
    if (auto r = labdata::apply_mapping(in.map, kv); !r) throw Error(fmt::format("--map {}: {}", kv, r.error().message));
    in.have_map = true;
  }
  in.map.loading = in.gds.loading = loading_of(loading);
  auto run = take(labdata::read_test(file, in));
  if (cu) run.read.curve.cu = *cu;
  auto r = take(labdata::analyze_run(run, file, options(q_s_strain, window, onset_k, cs_window)));
  r.json["warnings"] = run.read.warnings;
  return to_python(r.json);
}

std::vector<double> vec(const py::handle& a, const char* name, double scale) {
  auto arr = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!arr || arr.ndim() != 1) throw Error(fmt::format("{}: expected a 1-D array of numbers", name));
  std::vector<double> v(arr.data(), arr.data() + arr.size());
  for (double& x : v) x *= scale;
  return v;
}

py::object analyze_curve(const py::object& eps_a, const py::object& q_kPa, const py::object& p_kPa,
                         const py::object& eps_v, const py::object& e, const py::object& du_kPa,
                         const std::optional<std::string>& loading, std::optional<double> p0_kPa,
                         std::optional<double> e0, std::optional<double> cu, const std::string& name, double q_s_strain,
                         double window, double onset_k, double cs_window) {
  analysis::TestCurve c;
  c.name = name;
  c.loading = loading_of(loading);
  c.eps_a = vec(eps_a, "eps_a", 1);
  c.q = vec(q_kPa, "q_kPa", 1e3);
  c.p = vec(p_kPa, "p_kPa", 1e3);
  c.eps_v = eps_v.is_none() ? std::vector<double>(c.eps_a.size(), 0.0) : vec(eps_v, "eps_v", 1);
  if (!e.is_none()) c.e = vec(e, "e", 1);
  if (!du_kPa.is_none()) c.du = vec(du_kPa, "du_kPa", 1e3);
  if (p0_kPa) c.p0 = *p0_kPa * 1e3;
  if (e0) c.e0 = *e0;
  if (cu) c.cu = *cu;
  if (c.loading == analysis::Loading::Unknown)
    throw Error("loading: give 'CIDC' (drained) or 'CIUC' (undrained) for a curve given as arrays");
  return to_python(take(analysis::results_json(c, options(q_s_strain, window, onset_k, cs_window))));
}

}  // namespace

void bind_analysis(py::module_& m) {
  const analysis::AnalysisOptions d;
  m.def("analyze", &analyze_file, py::arg("path"), py::kw_only(), py::arg("maps") = std::vector<std::string>{},
        py::arg("loading") = py::none(), py::arg("cu") = py::none(), py::arg("q_s_strain") = d.q_s_strain,
        py::arg("window") = d.smoothing_window, py::arg("onset_k") = d.onset_k, py::arg("cs_window") = d.cs_window,
        R"(SPEC §8 results of one test file, as `grainlab analyze FILE --json` gives them (its "tests"
entry, plus the reader's "warnings"): a history.csv or a run folder, a GDSLAB export, or a lab
CSV/TSV with maps ["eps_a=COLUMN", "q=COLUMN", ...] (--map). Units as the keys say (q_kPa,
p0_kPa, phi_cs_deg, ...); strains [-]. Options as the CLI's: q_s_strain [-], window (smoothing, in
eps_a [-]), onset_k, cs_window [-].)");
  m.def("analyze_curve", &analyze_curve, py::arg("eps_a"), py::arg("q_kPa"), py::arg("p_kPa"), py::kw_only(),
        py::arg("eps_v") = py::none(), py::arg("e") = py::none(), py::arg("du_kPa") = py::none(),
        py::arg("loading") = py::none(), py::arg("p0_kPa") = py::none(), py::arg("e0") = py::none(),
        py::arg("cu") = py::none(), py::arg("name") = "curve", py::arg("q_s_strain") = d.q_s_strain,
        py::arg("window") = d.smoothing_window, py::arg("onset_k") = d.onset_k, py::arg("cs_window") = d.cs_window,
        R"(SPEC §8 results of a curve given as arrays (history.csv's names and units: eps_a [-],
q_kPa, p_kPa, eps_v [-] (default 0: undrained), e [-], du_kPa), loading 'CIDC' or 'CIUC'
(required), p0_kPa (default the first p), e0, cu: what a run writes under "results" in
summary.json.)");
}

}  // namespace grainlab::python
