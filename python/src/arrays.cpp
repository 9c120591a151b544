// numpy arrays in and out of the engine's flat buffers. Inputs are converted once (any
// C-contiguous or strided array of a numeric dtype); outputs view the engine's buffers where the
// layout allows (faces, and each coordinate axis) and copy only the interleaved (n, 3) positions.
#include <cstring>
#include <limits>

#include "binding.hpp"

namespace lode::python {

namespace {

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// `obj` as a C-contiguous 2-D float64 array with `cols` columns (cols2: another accepted count).
py::array_t<double, py::array::c_style> as_rows(const py::handle& obj, const std::string& what, py::ssize_t cols,
                                                 py::ssize_t cols2 = -1) {
  const py::array any = py::array::ensure(obj);
  if (!any) throw InvalidInput(what + ": expected an array of shape (n, " + std::to_string(cols) + ")");
  const char kind = any.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw InvalidInput(what + ": expected numbers, got dtype " + std::string(py::str(any.dtype())));
  if (any.ndim() != 2 || (any.shape(1) != cols && any.shape(1) != cols2))
    throw InvalidInput(what + ": expected shape (n, " + std::to_string(cols) +
                       (cols2 > 0 ? ") or (n, " + std::to_string(cols2) : std::string()) + "), got " + shape_text(any));
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(any);
}

// The capsule a view's base holds: the mesh's owner, and the export it counts on a model.
struct ViewKeep {
  PyMesh mesh;
  explicit ViewKeep(PyMesh m) : mesh(std::move(m)) {
    if (mesh.model) mesh.model->exports.fetch_add(1);
  }
  ~ViewKeep() {
    if (mesh.model) mesh.model->exports.fetch_sub(1);
  }
};

template <class T>
py::array read_only_view(const PyMesh& m, const T* data, std::vector<py::ssize_t> shape) {
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t stride = sizeof(T);
  for (std::size_t k = shape.size(); k-- > 0;) {
    strides[k] = stride;
    stride *= shape[k];
  }
  py::capsule keep(new ViewKeep(m), [](void* p) { delete static_cast<ViewKeep*>(p); });
  // An empty vector's data() may be null; numpy wants a pointer even for zero elements.
  static const T empty{};
  py::array a(py::dtype::of<T>(), shape, strides, data ? data : &empty, keep);
  a.attr("flags").attr("writeable") = false;
  return a;
}

}  // namespace

Mesh mesh_from_arrays(const py::handle& vertices, const py::handle& faces) {
  const auto v = as_rows(vertices, "Mesh: vertices", 3);
  Mesh mesh;
  const auto n = static_cast<std::size_t>(v.shape(0));
  mesh.x.resize(n), mesh.y.resize(n), mesh.z.resize(n);
  const double* p = v.data();
  for (std::size_t i = 0; i < n; ++i) {
    mesh.x[i] = p[3 * i];
    mesh.y[i] = p[3 * i + 1];
    mesh.z[i] = p[3 * i + 2];
  }
  const py::array f = py::array::ensure(faces);
  if (!f) throw InvalidInput("Mesh: faces: expected an integer array of shape (m, 3)");
  const char kind = f.dtype().kind();
  if (kind != 'i' && kind != 'u')
    throw InvalidInput("Mesh: faces: expected integer vertex ids, got dtype " + std::string(py::str(f.dtype())));
  if (f.ndim() != 2 || f.shape(1) != 3) throw InvalidInput("Mesh: faces: expected shape (m, 3), got " + shape_text(f));
  const auto count = static_cast<std::size_t>(f.shape(0)) * 3;
  mesh.tri.resize(count);
  if (kind == 'u' && f.itemsize() == 4 && (f.flags() & py::array::c_style)) {
    if (count) std::memcpy(mesh.tri.data(), f.data(), count * sizeof(uint32_t));
  } else {
    // Other integer types go through int64 (uint64 ids above 2^63 would wrap negative and be
    // refused below, as out of range).
    const auto wide = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(f);
    const int64_t* q = wide.data();
    for (std::size_t k = 0; k < count; ++k) {
      if (q[k] < 0 || q[k] > std::numeric_limits<uint32_t>::max())
        throw InvalidInput("Mesh: face " + std::to_string(k / 3) + " has vertex id " + std::to_string(q[k]) +
                           " (ids run from 0 to " + std::to_string(n == 0 ? 0 : n - 1) + ")");
      mesh.tri[k] = static_cast<uint32_t>(q[k]);
    }
  }
  return mesh;
}

Polylines polylines_from_list(const py::handle& lines, const std::string& what) {
  if (py::isinstance<py::array>(lines) || py::isinstance<py::str>(lines) || !py::isinstance<py::sequence>(lines))
    throw InvalidInput(what + ": expected a list of (k, 3) arrays, one per polyline");
  Polylines out;
  std::size_t index = 0;
  for (const py::handle item : lines) {
    const auto a = as_rows(item, what + "[" + std::to_string(index) + "]", 3);
    const auto k = static_cast<std::size_t>(a.shape(0));
    const double* p = a.data();
    // As the CSV reader: three or more points ending on the first make a loop, stored once.
    const bool closed = k >= 3 && p[3 * (k - 1)] == p[0] && p[3 * (k - 1) + 1] == p[1] && p[3 * (k - 1) + 2] == p[2];
    out.begin_polyline(closed);
    for (std::size_t i = 0; i < (closed ? k - 1 : k); ++i) out.add_point(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    ++index;
  }
  return out;
}

py::list polylines_to_list(const Polylines& lines) {
  py::list out;
  for (std::size_t i = 0; i < lines.num_polylines(); ++i) {
    const std::size_t b = lines.start[i], k = lines.size(i), rows = k + (lines.closed[i] ? 1 : 0);
    py::array_t<double> a({static_cast<py::ssize_t>(rows), py::ssize_t{3}});
    double* p = a.mutable_data();
    for (std::size_t j = 0; j < rows; ++j) {
      const std::size_t s = b + (j < k ? j : 0);
      p[3 * j] = lines.x[s];
      p[3 * j + 1] = lines.y[s];
      p[3 * j + 2] = lines.z[s];
    }
    out.append(a);
  }
  return out;
}

PointSet points_from_array(const py::handle& points, const std::string& what) {
  const auto a = as_rows(points, what, 3, 6);
  const auto n = static_cast<std::size_t>(a.shape(0));
  const auto cols = static_cast<std::size_t>(a.shape(1));
  PointSet s;
  s.x.resize(n), s.y.resize(n), s.z.resize(n);
  if (cols == 6) s.nx.resize(n), s.ny.resize(n), s.nz.resize(n);
  const double* p = a.data();
  for (std::size_t i = 0; i < n; ++i) {
    s.x[i] = p[cols * i], s.y[i] = p[cols * i + 1], s.z[i] = p[cols * i + 2];
    if (cols == 6) s.nx[i] = p[6 * i + 3], s.ny[i] = p[6 * i + 4], s.nz[i] = p[6 * i + 5];
  }
  return s;
}

py::array points_to_array(const PointSet& s) {
  const std::size_t n = s.size(), cols = s.has_normals() ? 6 : 3;
  py::array_t<double> a({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(cols)});
  double* p = a.mutable_data();
  for (std::size_t i = 0; i < n; ++i) {
    p[cols * i] = s.x[i], p[cols * i + 1] = s.y[i], p[cols * i + 2] = s.z[i];
    if (cols == 6) p[6 * i + 3] = s.nx[i], p[6 * i + 4] = s.ny[i], p[6 * i + 5] = s.nz[i];
  }
  return a;
}

py::array faces_view(const PyMesh& m) {
  const MeshReadLock lock(m);
  return read_only_view(m, m.mesh->tri.data(), {static_cast<py::ssize_t>(m.mesh->num_faces()), 3});
}

py::array coordinate_view(const PyMesh& m, int axis) {
  const MeshReadLock lock(m);
  const std::vector<double>& c = axis == 0 ? m.mesh->x : axis == 1 ? m.mesh->y : m.mesh->z;
  return read_only_view(m, c.data(), {static_cast<py::ssize_t>(c.size())});
}

py::array vertices_array(const PyMesh& m) {
  const MeshReadLock lock(m);
  const Mesh& mesh = *m.mesh;
  const std::size_t n = mesh.num_vertices();
  py::array_t<double> a({static_cast<py::ssize_t>(n), py::ssize_t{3}});
  double* p = a.mutable_data();
  for (std::size_t i = 0; i < n; ++i) {
    p[3 * i] = mesh.x[i];
    p[3 * i + 1] = mesh.y[i];
    p[3 * i + 2] = mesh.z[i];
  }
  a.attr("flags").attr("writeable") = false;
  return a;
}

}  // namespace lode::python
