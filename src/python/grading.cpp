// Gradings: grainlab.Grading (a family: d50_mm, cu; or a sieve CSV), its characteristic sizes as
// `grainlab grading --json` writes them, and the realised grading of N spheres drawn by number.
#include <fmt/core.h>

#include "grading/grading.hpp"
#include "grading/sampler.hpp"
#include "python/common.hpp"

namespace grainlab::python {
namespace {

namespace gg = grainlab::grading;

gg::GradingCurve family(double d50_mm, double cu, const std::string& fam, std::optional<double> dmin_mm,
                        std::optional<double> dmax_mm) {
  gg::FamilyDef def;
  def.family = take(gg::parse_family(fam));
  def.d50_m = d50_mm * 1e-3;
  def.cu = cu;
  if (dmin_mm) def.d_min_m = *dmin_mm * 1e-3;
  if (dmax_mm) def.d_max_m = *dmax_mm * 1e-3;
  return take(gg::make_grading(def));
}

py::array_t<double> mm(const std::vector<double>& m) {
  std::vector<double> v = m;
  for (double& x : v) x *= 1e3;
  return array_of(v);
}

}  // namespace

void bind_grading(py::module_& m) {
  py::class_<gg::GradingCurve>(m, "Grading", R"(A grading curve (docs/grading.md): mass passing against size.

Grading(d50_mm, cu, family="log-linear", dmin_mm=None, dmax_mm=None) or Grading.from_file(sieve CSV).
Sizes in mm, passing as fractions [0, 1].)")
      .def(py::init(&family), py::arg("d50_mm"), py::arg("cu"), py::arg("family") = "log-linear",
           py::arg("dmin_mm") = py::none(), py::arg("dmax_mm") = py::none())
      .def_static("from_file", [](const py::object& path) { return take(gg::read_sieve_csv(as_path(path))); },
                  py::arg("path"), "A sieve CSV (docs/grading.md); errors name the file and line.")
      .def_property_readonly("diameters_mm", [](const gg::GradingCurve& c) { return mm(c.diameters()); },
                             "The curve's sizes [mm], increasing (copy).")
      .def_property_readonly("passing", [](const gg::GradingCurve& c) { return array_of(c.passing()); },
                             "Mass fraction passing at each size [-] (copy).")
      .def_property_readonly("description", &gg::GradingCurve::description)
      .def_property_readonly("characteristics", [](const gg::GradingCurve& c) { return to_python(gg::to_json(c.characteristics())); },
                             "d10_mm, d30_mm, d50_mm, d60_mm, cu, cc, d_min_mm, d_max_mm (as `grainlab grading --json`).")
      .def("passing_at", [](const gg::GradingCurve& c, double d_mm) { return c.passing_at(d_mm * 1e-3); }, py::arg("d_mm"),
           "Mass fraction passing size d_mm [-].")
      .def("diameter_at", [](const gg::GradingCurve& c, double f) { return c.diameter_at(f) * 1e3; }, py::arg("fraction"),
           "The size [mm] at which `fraction` of the mass passes.")
      .def("sample", [](const gg::GradingCurve& c, std::size_t n, std::uint64_t seed, const std::string& method, double jitter) {
        gg::SamplerOptions o;
        o.method = take(gg::parse_sampling_method(method));
        o.jitter = jitter;
        const auto s = gg::sample_specimen(c, n, seed, o);
        py::dict d;
        d["diameters_mm"] = mm(s.diameters_m);
        d["realised"] = to_python(gg::to_json(s.realised));
        d["max_passing_error"] = s.max_passing_error;
        return d;
      }, py::arg("n"), py::arg("seed") = 1, py::arg("method") = "mass-balanced", py::arg("jitter") = 0.0,
         "N sphere sizes drawn by number (grainlab grading --n): {'diameters_mm', 'realised' (characteristics), "
         "'max_passing_error' [-]}.");
}

}  // namespace grainlab::python
