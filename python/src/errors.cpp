// The engine's exceptions as Python ones, one for one, with the engine's message (what the
// `lode` command prints after "error: "): lode.Error and under it InvalidInput, ConstraintError,
// IoError and Cancelled. Nothing else of the engine reaches Python as a crash: other C++
// exceptions become RuntimeError (std::bad_alloc MemoryError), as pybind11 maps them.
#include "binding.hpp"

namespace lode::python {

namespace {

// Created once with the module and never freed: the translator may run until the interpreter
// ends, and Python owns the class objects.
struct Exceptions {
  PyObject *error, *invalid, *constraint, *io, *cancelled, *read_warning;
};
Exceptions* g_exceptions = nullptr;

PyObject* make(py::module_& m, const char* name, PyObject* base, const char* doc) {
  const std::string qualified = std::string("lode.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, base, nullptr);
  if (!type) throw py::error_already_set();
  Py_INCREF(type);
  m.add_object(name, py::handle(type));
  return type;
}

}  // namespace

void bind_errors(py::module_& m) {
  auto* e = new Exceptions{};
  e->error = make(m, "Error", PyExc_Exception, "Base of every error Lode raises.");
  e->invalid = make(m, "InvalidInput", e->error,
                    "The input is malformed or unusable (bad file contents, bad parameters); the message names "
                    "the file, line, element or parameter at fault. `lode` exits 2.");
  e->constraint = make(m, "ConstraintError", e->error,
                       "A constraint could not be honoured (a control point matches nothing within the limit). "
                       "`lode` exits 1.");
  e->io = make(m, "IoError", e->error, "A file could not be opened, read, written or renamed. `lode` exits 2.");
  e->cancelled = make(m, "Cancelled", e->error,
                      "The call's lode.CancelFlag was raised; the call stopped and returned nothing.");
  e->read_warning = make(m, "ReadWarning", PyExc_UserWarning,
                         "Something a read skipped: an OMF element of a kind Lode does not use, an attribute, "
                         "the surfaces not picked by element=. The read itself succeeded.");
  g_exceptions = e;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InvalidInput& x) {
      PyErr_SetString(g_exceptions->invalid, x.what());
    } catch (const ConstraintError& x) {
      PyErr_SetString(g_exceptions->constraint, x.what());
    } catch (const IoError& x) {
      PyErr_SetString(g_exceptions->io, x.what());
    } catch (const Cancelled& x) {
      PyErr_SetString(g_exceptions->cancelled, x.what());
    } catch (const Error& x) {
      PyErr_SetString(g_exceptions->error, x.what());
    }
  });
}

void warn_read(const std::vector<std::string>& messages) {
  for (const std::string& w : messages)
    if (PyErr_WarnEx(g_exceptions->read_warning, w.c_str(), 1) != 0) throw py::error_already_set();
}

}  // namespace lode::python
