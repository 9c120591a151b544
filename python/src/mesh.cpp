// lode.Mesh and the readers and writers of meshes, polylines and points.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <optional>

#include "binding.hpp"
#include "lode/check.hpp"
#include "lode/io.hpp"

namespace lode::python {

namespace {

io::ReadOptions read_options(const std::optional<std::string>& element, std::vector<std::string>& warnings) {
  io::ReadOptions o;
  if (element) o.element = *element;
  o.warnings = &warnings;
  return o;
}

std::string with_commas(std::size_t n) {
  std::string s = std::to_string(n);
  for (auto k = static_cast<std::ptrdiff_t>(s.size()) - 3; k > 0; k -= 3) s.insert(static_cast<std::size_t>(k), ",");
  return s;
}

}  // namespace

void bind_mesh(py::module_& m) {
  py::class_<PyMesh>(m, "Mesh", R"(A triangle mesh in world coordinates (model units, usually metres).

Mesh(vertices, faces): vertices of shape (n, 3) (converted once to float64), faces of shape (m, 3)
with integer vertex ids (converted once to uint32), counter-clockwise seen from outside. Any array
layout is accepted. A Mesh is immutable; the results of the calls are new meshes.

.faces, .x, .y, .z view the engine's buffers (read-only numpy arrays, no copy); .vertices is
an (n, 3) read-only copy, because the engine stores x, y and z as separate arrays. Take
array.copy() for a writable array.)")
      .def(py::init([] { return own(Mesh{}); }), "An empty mesh.")
      .def(py::init([](const py::handle& vertices, const py::handle& faces) {
             Mesh mesh = mesh_from_arrays(vertices, faces);
             validate_mesh(mesh, "Mesh");
             return own(std::move(mesh));
           }),
           py::arg("vertices"), py::arg("faces"))
      .def_property_readonly("vertices", &vertices_array,
                             "(n, 3) float64 positions, read-only. A copy: the engine keeps x, y, z apart (see .x).")
      .def_property_readonly("faces", &faces_view, "(m, 3) uint32 vertex ids, a read-only view (no copy).")
      .def_property_readonly("x", [](const PyMesh& s) { return coordinate_view(s, 0); },
                             "(n,) float64 x coordinates, a read-only view (no copy).")
      .def_property_readonly("y", [](const PyMesh& s) { return coordinate_view(s, 1); },
                             "(n,) float64 y coordinates, a read-only view (no copy).")
      .def_property_readonly("z", [](const PyMesh& s) { return coordinate_view(s, 2); },
                             "(n,) float64 z coordinates, a read-only view (no copy).")
      .def_property_readonly("num_vertices", [](const PyMesh& s) {
        const MeshReadLock lock(s);
        return s.mesh->num_vertices();
      })
      .def_property_readonly("num_faces", [](const PyMesh& s) {
        const MeshReadLock lock(s);
        return s.mesh->num_faces();
      })
      .def("copy", [](const PyMesh& s) {
        const MeshReadLock lock(s);
        return own(*s.mesh);
      }, "A Mesh of its own (a resident model's mesh as it is now, detached from later updates).")
      .def("__eq__", [](const PyMesh& a, const PyMesh& b) {
        if (a.model && a.model == b.model) return true;
        // One model's lock at a time (two threads comparing two models either way round).
        std::shared_ptr<const Mesh> first = a.mesh;
        if (a.model) {
          const MeshReadLock la(a);
          first = std::make_shared<const Mesh>(*a.mesh);
        }
        const MeshReadLock lb(b);
        return *first == *b.mesh;
      }, py::is_operator())
      .def("__repr__", [](const PyMesh& s) {
        const MeshReadLock lock(s);
        return "lode.Mesh(" + with_commas(s.mesh->num_vertices()) + " vertices, " + with_commas(s.mesh->num_faces()) +
               " faces" + (s.model ? ", of a lode.Model" : "") + ")";
      });

  m.def("read_mesh", [](const std::filesystem::path& path, const std::optional<std::string>& element) {
    std::vector<std::string> warnings;
    Mesh mesh = run_released(CallOptions{}, [&] { return io::read_mesh(path, read_options(element, warnings)); });
    warn_read(warnings);
    return own(std::move(mesh));
  }, py::arg("path"), py::kw_only(), py::arg("element") = py::none(),
        R"(Reads a mesh; the format from the extension (.obj .ply .stl .off .ts .dxf .dtm .omf .vtp).
element: for an OMF file, the surface to read, by name or "#N" (the N-th, from 1); None: the file's
only surface (InvalidInput listing them when there are several). What the read skipped (other
elements, attributes) is issued as lode.ReadWarning. Raises InvalidInput naming the file and line
(or byte offset, or element) at fault, IoError when it cannot be read.)");
  m.def("write_mesh", [](const PyMesh& mesh, const std::filesystem::path& path, bool binary) {
    const MeshReadLock lock(mesh);
    io::WriteOptions o;
    o.binary = binary;
    run_released(CallOptions{}, [&] { io::write_mesh(*mesh.mesh, path, o); });
  }, py::arg("mesh"), py::arg("path"), py::arg("binary") = true,
        R"(Writes a mesh atomically (temporary file, then renamed); the format from the extension.
binary: PLY and STL binary (the `lode` command's choice), else ASCII.)");
  m.def("read_polylines", [](const std::filesystem::path& path, const std::optional<std::string>& element) {
    std::vector<std::string> warnings;
    const Polylines p =
        run_released(CallOptions{}, [&] { return io::read_polylines(path, read_options(element, warnings)); });
    warn_read(warnings);
    return polylines_to_list(p);
  }, py::arg("path"), py::kw_only(), py::arg("element") = py::none(),
        R"(Reads polylines (.csv .obj .pl .dxf .str .gmt .utm .omf .vtp) as a list of (k, 3) float64 arrays.
A closed polyline ends with its first point repeated (how every text format marks a loop).
element: for an OMF file, the line set to read by name; None: every line set merged. What the read
skipped is issued as lode.ReadWarning.)");
  m.def("write_polylines", [](const py::handle& lines, const std::filesystem::path& path) {
    const Polylines p = polylines_from_list(lines, "write_polylines: lines");
    run_released(CallOptions{}, [&] { io::write_polylines(p, path); });
  }, py::arg("lines"), py::arg("path"), R"(Writes a list of (k, 3) arrays as polylines, atomically. An array
whose last point repeats its first (3 points or more) is a closed polyline.)");
  m.def("read_points", [](const std::filesystem::path& path, const std::optional<std::string>& element) {
    std::vector<std::string> warnings;
    const PointSet p = run_released(CallOptions{}, [&] { return io::read_points(path, read_options(element, warnings)); });
    warn_read(warnings);
    return points_to_array(p);
  }, py::arg("path"), py::kw_only(), py::arg("element") = py::none(),
        R"(Reads constraint points (.csv x,y,z[,nx,ny,nz], .obj v, or an OMF file's point sets) as an
(n, 3) array, or (n, 6) with outward normals. element: for an OMF file, the point set to read by
name; None: every point set. What the read skipped is issued as lode.ReadWarning.)");
}

}  // namespace lode::python
