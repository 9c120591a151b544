// The compiled part of the `lode` package (lode._lode); python/lode/__init__.py re-exports it.
#include "binding.hpp"

PYBIND11_MODULE(_lode, m) {
  m.doc() = "Lode: keeps orebody wireframes up to date (local updating, snapping, clipping, implicit rebuild)";
  m.attr("__version__") = LODE_VERSION;
  lode::python::bind_errors(m);
  lode::python::bind_call(m);
  lode::python::bind_mesh(m);
  lode::python::bind_operations(m);
  lode::python::bind_model(m);
}
