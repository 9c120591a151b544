// What every long call shares: the thread cap and cancel flag (lode.CancelFlag), the report
// dicts, and the lock a read of a resident model's mesh takes.
#include "binding.hpp"

namespace lode::python {

namespace {

// lode.CancelFlag: raised from any thread (a server's request handler, a signal handler), seen
// by the running call at its next stage boundary.
struct CancelFlag {
  std::shared_ptr<std::atomic<bool>> flag = std::make_shared<std::atomic<bool>>(false);
};

}  // namespace

RunControl CallOptions::control() const {
  RunControl c;
  c.cancel = cancel.get();
  return c;
}

CallOptions call_options(int threads, const py::object& cancel, const std::string& units) {
  if (threads < 0) throw InvalidInput("threads: must be 0 or more (0: all cores), got " + std::to_string(threads));
  if (units != "m" && units != "ft") throw InvalidInput("units: expected 'm' or 'ft', got '" + units + "'");
  CallOptions o;
  o.threads = threads;
  o.units = units;
  if (!cancel.is_none()) {
    if (!py::isinstance<CancelFlag>(cancel)) throw InvalidInput("cancel: expected a lode.CancelFlag or None");
    o.cancel = cancel.cast<const CancelFlag&>().flag;
  }
  return o;
}

py::dict report_dict(const std::string& json_text) {
  // json.loads keeps the engine's key order in the dict.
  return py::module_::import("json").attr("loads")(json_text);
}

PyMesh own(Mesh m) { return PyMesh{std::make_shared<const Mesh>(std::move(m)), nullptr}; }

MeshReadLock::MeshReadLock(const PyMesh& m) {
  if (!m.model) return;
  py::gil_scoped_release release;
  lock_ = std::unique_lock<std::mutex>(m.model->mutex);
}

void bind_call(py::module_& m) {
  py::class_<CancelFlag>(m, "CancelFlag",
                         "A flag that stops a running call: pass it as cancel= and call set() from another thread; "
                         "the call raises lode.Cancelled at its next stage boundary and returns nothing.")
      .def(py::init<>())
      .def("set", [](CancelFlag& c) { c.flag->store(true); }, "Raise the flag.")
      .def("clear", [](CancelFlag& c) { c.flag->store(false); }, "Lower it again, for the next call.")
      .def_property_readonly("is_set", [](const CancelFlag& c) { return c.flag->load(); });
}

}  // namespace lode::python
