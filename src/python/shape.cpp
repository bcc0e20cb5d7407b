// Grain shape on an image array: grainlab.shape (shape::analyse_image, the pipeline of
// `grainlab shape`; each grain and the summary with the CLI's keys, shape::grain_json).
#include <fmt/core.h>

#include "python/common.hpp"
#include "shape/analysis.hpp"
#include "shape/report.hpp"

namespace grainlab::python {
namespace {

shape::GreyImage grey_of(const py::object& image) {
  if (py::isinstance<py::str>(image) || py::hasattr(image, "__fspath__")) return take(shape::read_image(as_path(image)));
  auto a = py::array::ensure(image);
  if (!a || a.ndim() != 2) throw Error("image: expected a 2-D array (height, width) of uint8 or uint16 grey levels, or a file");
  const bool u8 = py::isinstance<py::array_t<std::uint8_t>>(a), u16 = py::isinstance<py::array_t<std::uint16_t>>(a);
  if (!u8 && !u16) throw Error(fmt::format("image: expected dtype uint8 or uint16, got {}", py::str(a.dtype()).cast<std::string>()));
  const int h = static_cast<int>(a.shape(0)), w = static_cast<int>(a.shape(1));
  shape::GreyImage g(w, h, u16 ? 16 : 8);
  if (u8) {
    auto r = py::array_t<std::uint8_t>::ensure(a).unchecked<2>();
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) g.at(x, y) = r(y, x);
  } else {
    auto r = py::array_t<std::uint16_t>::ensure(a).unchecked<2>();
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) g.at(x, y) = r(y, x);
  }
  return g;
}

py::object analyse(const py::object& image, double min_area_px, std::optional<double> threshold, bool invert, bool separate,
                   double separation_depth_px, std::optional<double> pixel_size_mm) {
  shape::ShapeOptions o;
  o.min_area_px = min_area_px;
  o.threshold = threshold;
  o.invert = invert;
  o.separate = separate;
  o.separation_depth_px = separation_depth_px;
  o.pixel_size_mm = pixel_size_mm;
  take(o.validate());
  const auto g = grey_of(image);
  const auto r = take(shape::analyse_image(g, o, "array"));
  nlohmann::json grains = nlohmann::json::array();
  std::vector<double> betas, minors;
  for (const auto& gr : r.grains) {
    grains.push_back(shape::grain_json(gr, o.pixel_size_mm));
    betas.push_back(gr.beta);
    minors.push_back(gr.length_minor_px);
  }
  nlohmann::json doc = {{"width", r.width}, {"height", r.height}, {"grains", grains}};
  if (!betas.empty()) {
    doc["summary"] = shape::summary_json(shape::summarise(betas, minors));
    doc["histogram"] = shape::histogram_json(shape::beta_histogram(betas));
  } else {
    doc["summary"] = nullptr;  // no grain: nothing to summarise (the CLI reports it as a failure)
    doc["histogram"] = nullptr;
  }
  return to_python(doc);
}

}  // namespace

void bind_shape(py::module_& m) {
  const shape::ShapeOptions d;
  m.def("shape", &analyse, py::arg("image"), py::kw_only(), py::arg("min_area_px") = d.min_area_px,
        py::arg("threshold") = py::none(), py::arg("invert") = d.invert, py::arg("separate") = d.separate,
        py::arg("separation_depth_px") = d.separation_depth_px, py::arg("pixel_size_mm") = py::none(),
        R"(Grain shape beta = L_M / L_m (docs/shape.md) of an image: a 2-D uint8/uint16 array (rows
= y, downwards) or a PNG/JPEG file. Returns {'width', 'height', 'grains': [per grain: grain, x_px,
y_px, area_px, d_eq_px, L_M_px, L_m_px, beta, orientation_deg, convexity, hull_area_px, and with
pixel_size_mm also area_mm2, d_eq_mm, L_M_mm, L_m_mm], 'summary' (count, beta_mean, ...),
'histogram'} with `grainlab shape`'s keys; summary and histogram are None when no grain is found.
threshold: fraction of full scale (default Otsu); min_area_px [px]; separate: split touching grains.)");
}

}  // namespace grainlab::python
