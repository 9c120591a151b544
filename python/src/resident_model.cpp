// lode.Model: the resident model a server keeps per orebody (lode::Model): mesh, corner table and
// spatial index built once, patched in place by each update, rolled back on error.
#include "binding.hpp"
#include "lode/check.hpp"
#include "lode/report.hpp"
#include "update_args.hpp"

namespace lode::python {

namespace {

// Holds the model's mutex for a call, waiting with the GIL released.
std::unique_lock<std::mutex> lock_model(ResidentModel& r) {
  py::gil_scoped_release release;
  return std::unique_lock<std::mutex>(r.mutex);
}

}  // namespace

void bind_model(py::module_& m) {
  static const std::string update_doc =
      std::string(R"(update(lines, **params) -> dict

Updates the resident mesh in place from control polylines (a list of (k, 3) arrays; closed loops end
on their first point) and returns the dict `lode update --report` writes. On any error the model is
unchanged. Refused (lode.Error) while numpy arrays viewing the mesh (.mesh.faces, .mesh.x, ...)
are alive, because the update may move the buffers under them: drop them or take copies first.

)") + kUpdateKeywords;
  py::class_<ResidentModel, std::shared_ptr<ResidentModel>>(m, "Model", R"(A resident model for servers applying many updates to one orebody (lode::Model): the mesh, its
corner table and its spatial index are built once and patched after each update. A mesh whose
faces come in mixed order is unified on construction. Calls on one model are serialised; calls on
different models run at once in different threads (the GIL is released).)")
      .def(py::init([](const PyMesh& mesh, int threads) {
             const CallOptions call = call_options(threads, py::none());
             const MeshReadLock lock(mesh);
             return run_released(call, [&] { return std::make_shared<ResidentModel>(*mesh.mesh); });
           }),
           py::arg("mesh"), py::kw_only(), py::arg("threads") = 0,
           "Builds the model from a copy of mesh (threads: TBB threads for the build, 0: all cores).")
      .def(
          "update",
          [](const std::shared_ptr<ResidentModel>& self, const py::handle& lines, const py::kwargs& kwargs) {
            const UpdateArgs a = update_args(kwargs, false);
            const Polylines polylines = polylines_from_list(lines, "Model.update: lines");
            const auto lock = lock_model(*self);
            // Views are made and dropped only under the GIL, which this thread holds now.
            if (const long views = self->exports.load(); views > 0)
              throw Error("Model.update: " + std::to_string(views) +
                          " numpy array(s) view the model's mesh and the update may move its buffers; delete "
                          "them or take copies (array.copy(), Model.mesh.copy()) first");
            const UpdateReport r = run_released(a.call, [&] { return self->model.update(polylines, a.params); });
            return report_dict(report_json(r, a.call.units));
          },
          py::arg("lines"), update_doc.c_str())
      .def_property_readonly(
          "mesh", [](const std::shared_ptr<ResidentModel>& self) {
            // Aliasing: the Mesh shares ownership of the model, and always shows its current mesh.
            return PyMesh{std::shared_ptr<const Mesh>(self, &self->model.mesh()), self};
          },
          "The resident mesh as a lode.Mesh: a live view (later updates show through it); "
          ".copy() detaches a snapshot.")
      .def(
          "check",
          [](const std::shared_ptr<ResidentModel>& self, bool self_intersections, std::size_t max_listed, const std::string& units, int threads,
             const py::object& cancel) {
            const CallOptions call = call_options(threads, cancel, units);
            CheckParams p;
            p.self_intersections = self_intersections;
            p.max_listed = max_listed;
            p.control = call.control();
            const auto lock = lock_model(*self);
            const CheckReport r = run_released(call, [&] { return check(self->model.mesh(), p); });
            return report_dict(report_json(r, call.units));
          },
          py::kw_only(), py::arg("self_intersections") = true, py::arg("max_listed") = 100, py::arg("units") = "m", py::arg("threads") = 0,
          py::arg("cancel") = py::none(), "lode.check of the resident mesh (the dict `lode check --report` writes).")
      .def("__repr__", [](const std::shared_ptr<ResidentModel>& self) {
        const auto lock = lock_model(*self);
        return "lode.Model(" + std::to_string(self->model.mesh().num_vertices()) + " vertices, " +
               std::to_string(self->model.mesh().num_faces()) + " faces)";
      });
}

}  // namespace lode::python
