// grainlab._grainlab: the compiled part of the Python module (grainlab/__init__.py re-exports it
// with the pure-Python helpers). One file per area: study, specimen, world, analysis, grading, shape.
#include "core/version.hpp"
#include "python/common.hpp"

PYBIND11_MODULE(_grainlab, m) {
  namespace gp = grainlab::python;
  m.doc() = "grainlab: a virtual triaxial laboratory for granular materials (DEM of spheres). "
            "SI units unless a name says otherwise (_kPa, _mm); stresses compression positive.";
  auto error = gp::py::register_exception<gp::Error>(m, "Error", PyExc_ValueError);
  error.attr("__doc__") = "A grainlab error (a ValueError): bad input (file, line or key, what is expected) or a "
                          "failed run; the message is the one the grainlab CLI prints after 'grainlab CMD: '.";
  m.attr("__version__") = grainlab::version_string;
  gp::bind_study(m);
  gp::bind_specimen(m);
  gp::bind_world(m);
  gp::bind_analysis(m);
  gp::bind_grading(m);
  gp::bind_shape(m);
}
