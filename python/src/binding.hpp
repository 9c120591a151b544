// Shared pieces of the Python module: the mesh handle, the resident model, numpy conversions and
// the helper every long call goes through (GIL released, TBB capped at `threads`).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <tbb/task_arena.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <string>

#include "lode/control.hpp"
#include "lode/error.hpp"
#include "lode/mesh.hpp"
#include "lode/points.hpp"
#include "lode/update.hpp"

namespace lode::python {

namespace py = pybind11;

/// A resident model with what Python needs around it: a mutex (the GIL is released during its
/// calls, so two Python threads may reach one model) and a count of the numpy arrays viewing its
/// mesh (an update may reallocate the buffers under them, so it is refused while any is alive).
struct ResidentModel {
  explicit ResidentModel(Mesh m) : model(std::move(m)) {}
  std::mutex mutex;
  Model model;
  std::atomic<long> exports{0};
};

/// lode.Mesh: immutable from Python. Either owns its mesh, or views a resident model's mesh
/// (then `model` is set, keeps the model alive, and reads take the model's mutex).
struct PyMesh {
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<ResidentModel> model;
};

/// Holds a model's mutex for a read of its mesh (no-op for an owned mesh). Waits with the GIL
/// released, so a long update in another thread does not stall the interpreter.
class MeshReadLock {
 public:
  explicit MeshReadLock(const PyMesh& m);

 private:
  std::unique_lock<std::mutex> lock_;
};

// ---- numpy conversions (arrays.cpp) ----

/// (n, 3) float64 and (m, 3) integer arrays -> Mesh (one copy each: the engine's buffers are
/// its own std::vectors, and positions are stored as separate x, y, z arrays). Throws
/// InvalidInput naming the argument for a wrong shape or dtype, or ids out of range.
Mesh mesh_from_arrays(const py::handle& vertices, const py::handle& faces);
/// A list of (k, 3) arrays -> Polylines. A polyline whose last point repeats its first
/// (bit for bit, at least 4 points) is closed and stored once, as the file readers do.
Polylines polylines_from_list(const py::handle& lines, const std::string& what);
/// Polylines -> a list of (k, 3) float64 arrays, closed ones with their first point repeated.
py::list polylines_to_list(const Polylines& lines);
/// (n, 3) positions or (n, 6) positions and outward normals -> PointSet.
PointSet points_from_array(const py::handle& points, const std::string& what);
py::array points_to_array(const PointSet& points);

/// Read-only numpy views of a mesh's buffers (no copy); the array keeps the mesh (or model)
/// alive, and counts as an export of a model's mesh while it lives.
py::array faces_view(const PyMesh& m);
py::array coordinate_view(const PyMesh& m, int axis);
/// (n, 3) float64, read-only: a copy (x, y and z are separate buffers in the engine).
py::array vertices_array(const PyMesh& m);

// ---- calls (call.cpp) ----

/// The options every long call takes: `threads` (0: all cores) and `cancel` (a lode.CancelFlag
/// or None).
struct CallOptions {
  int threads = 0;
  /// The model's length unit, "m" or "ft": the report's lengths carry it in their keys
  /// (max_gap_m, area_m2, volume_m3), as the command's --units does. Coordinates are never converted.
  std::string units = "m";
  std::shared_ptr<std::atomic<bool>> cancel;  ///< kept alive for the call
  [[nodiscard]] RunControl control() const;
};
CallOptions call_options(int threads, const py::object& cancel, const std::string& units = "m");

/// Runs f() with the GIL released, inside a TBB arena of `threads` threads when threads > 0.
template <class F>
auto run_released(const CallOptions& opts, F&& f) {
  py::gil_scoped_release release;
  if (opts.threads > 0) {
    tbb::task_arena arena(opts.threads);
    return arena.execute(std::forward<F>(f));
  }
  return f();
}

/// A report as the engine writes it (JSON text, lode/report.hpp) -> a dict.
py::dict report_dict(const std::string& json_text);

/// PyMesh owning `m`.
PyMesh own(Mesh m);

/// Issues each message as a lode.ReadWarning (a UserWarning) with the GIL held: what a read
/// skipped (OMF elements, attributes). Raises when the warnings filter turns them into errors.
void warn_read(const std::vector<std::string>& messages);

// ---- the parts of the module (one file each) ----
void bind_errors(py::module_& m);
void bind_call(py::module_& m);
void bind_mesh(py::module_& m);
void bind_operations(py::module_& m);
void bind_model(py::module_& m);

}  // namespace lode::python
