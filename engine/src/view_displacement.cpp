// Signed displacement of a new mesh from an old one (lode/view.hpp): vertices at the bits of an
// old vertex are exactly 0 without a query; the rest get the signed distance to the old surface
// from kernels/spatial/signed_distance (closest point by Embree, refined in double, sign by the
// angle-weighted pseudo-normal), on a consistently oriented copy of the old mesh.
#include <limits>

#include "engine/src/mesh_view.hpp"
#include "engine/src/view_internal.hpp"
#include "kernels/spatial/scene.hpp"
#include "kernels/spatial/signed_distance.hpp"
#include "kernels/topology/corner_table.hpp"
#include "kernels/topology/orientation.hpp"
#include "lode/error.hpp"
#include "lode/view.hpp"

namespace lode {

namespace {

void validate(const Mesh& m, const char* what) {
  if (m.y.size() != m.x.size() || m.z.size() != m.x.size())
    throw InvalidInput(std::string("view: the ") + what + " mesh has x, y and z arrays of different lengths");
  if (m.tri.size() % 3 != 0)
    throw InvalidInput(std::string("view: the ") + what + " mesh's face array is not a multiple of 3 long");
  for (std::size_t i = 0; i < m.tri.size(); ++i)
    if (m.tri[i] >= m.num_vertices())
      throw InvalidInput(std::string("view: face ") + std::to_string(i / 3) + " of the " + what + " mesh uses vertex " +
                         std::to_string(m.tri[i]) + " of " + std::to_string(m.num_vertices()));
}

}  // namespace

namespace view_detail {

std::vector<double> signed_displacement(const Mesh& before, const Mesh& after, const PositionIds& ids,
                                        std::size_t& queried) {
  const std::size_t n = after.num_vertices();
  std::vector<double> d(n, 0.0);
  queried = 0;
  if (before.num_faces() == 0) {
    d.assign(n, std::numeric_limits<double>::quiet_NaN());
    return d;
  }
  std::vector<uint32_t> query;
  for (uint32_t v = 0; v < n; ++v)
    if (!ids.id_in_before[ids.after[v]]) query.push_back(v);
  queried = query.size();
  if (query.empty()) return d;

  // Mixed face order would flip the sign from face to face: orient a copy as repair does.
  Mesh oriented = before;
  kernels::VertexCorners vc = kernels::build_vertex_corners(oriented.tri, oriented.num_vertices());
  kernels::CornerTable ct = kernels::build_corner_table(oriented.tri, vc);
  const kernels::Orientation o = kernels::orient_consistently(view(oriented), ct, vc);
  if (o.flipped_faces > 0) {
    for (std::size_t f = 0; f < o.flip.size(); ++f)
      if (o.flip[f]) std::swap(oriented.tri[3 * f + 1], oriented.tri[3 * f + 2]);
    vc = kernels::build_vertex_corners(oriented.tri, oriented.num_vertices());
    ct = kernels::build_corner_table(oriented.tri, vc);
  }
  const kernels::MeshView mv = view(oriented);
  const kernels::Scene scene(mv);
  const kernels::PseudoNormals normals = kernels::build_pseudo_normals(mv, ct, vc);

  std::vector<double> qx(query.size()), qy(query.size()), qz(query.size()), out(query.size());
  for (std::size_t i = 0; i < query.size(); ++i) qx[i] = after.x[query[i]], qy[i] = after.y[query[i]], qz[i] = after.z[query[i]];
  kernels::signed_distances(mv, scene, normals, qx, qy, qz, out);
  for (std::size_t i = 0; i < query.size(); ++i) d[query[i]] = out[i];
  return d;
}

void validate_mesh(const Mesh& m, const char* what) { validate(m, what); }

}  // namespace view_detail

std::vector<double> signed_displacement(const Mesh& before, const Mesh& after) {
  validate(before, "old");
  validate(after, "new");
  const view_detail::PositionIds ids = view_detail::match_positions(before, after);
  std::size_t queried = 0;
  return view_detail::signed_displacement(before, after, ids, queried);
}

}  // namespace lode
