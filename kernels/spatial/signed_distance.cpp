// Signed distance by angle-weighted pseudo-normals (Baerentzen & Aanaes 2005); see
// signed_distance.hpp.
#include "kernels/spatial/signed_distance.hpp"

#include <cassert>
#include <cmath>
#include <limits>

#include "kernels/core/parallel.hpp"

namespace lode::kernels {

namespace {

Vec3d position(const MeshView& m, uint32_t v) { return {m.x[v], m.y[v], m.z[v]}; }

}  // namespace

PseudoNormals build_pseudo_normals(const MeshView& mesh, const CornerTable& ct, const VertexCorners& vc) {
  const std::size_t nf = mesh.num_faces(), nv = mesh.num_vertices();
  assert(ct.opp.size() == 3 * nf && vc.offset.size() == nv + 1);
  PseudoNormals n;
  n.face.assign(nf, Vec3d{0, 0, 0});
  n.vertex.assign(nv, Vec3d{0, 0, 0});
  n.opp = ct.opp;  // a view: no copy
  parallel_blocks(nf, 16384, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t f = lo; f < hi; ++f) {
      const Vec3d a = position(mesh, mesh.tri[3 * f]), b = position(mesh, mesh.tri[3 * f + 1]),
                  c = position(mesh, mesh.tri[3 * f + 2]);
      const Vec3d cr = cross(b - a, c - a);
      const double len = norm(cr);
      if (len > 0 && std::isfinite(len)) n.face[f] = cr / len;
    }
  });
  // The angle weights make the vertex normal independent of how the fan around the vertex is
  // triangulated, which is what makes the sign test exact at vertices.
  parallel_blocks(nv, 8192, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t v = lo; v < hi; ++v) {
      Vec3d sum{0, 0, 0};
      for (uint32_t k = vc.offset[v]; k < vc.offset[v + 1]; ++k) {
        const uint32_t c = vc.corners[k];
        const Vec3d p = position(mesh, mesh.tri[c]);
        const Vec3d u = position(mesh, mesh.tri[next_corner(c)]) - p;
        const Vec3d w = position(mesh, mesh.tri[prev_corner(c)]) - p;
        const double angle = std::atan2(norm(cross(u, w)), dot(u, w));
        sum += angle * n.face[face_of(c)];
      }
      n.vertex[v] = sum;
    }
  });
  return n;
}

Vec3d pseudo_normal(const MeshView& mesh, const PseudoNormals& normals, uint32_t face, Location where, uint8_t index) {
  if (where == Location::vertex) return normals.vertex[mesh.tri[3 * face + index]];
  Vec3d normal = normals.face[face];
  if (where == Location::edge) {
    // Edge `index` runs from corner index to index+1; the corner opposite it is index+2.
    const uint32_t o = normals.opp[3 * face + (index + 2u) % 3u];
    if (o != kNoCorner) normal += normals.face[face_of(o)];
  }
  return normal;
}

void signed_distances(const MeshView& mesh, const Scene& scene, const PseudoNormals& normals,
                      std::span<const double> x, std::span<const double> y, std::span<const double> z,
                      std::span<double> out, double reach) {
  assert(out.size() == x.size() && y.size() == x.size() && z.size() == x.size());
  std::vector<SurfacePoint> sp(x.size());
  // No snapping tolerance: the feature (vertex, edge, face) must be the one the exact closest
  // point lies on, or the pseudo-normal of a neighbouring feature could give the wrong sign.
  QueryOptions options;
  options.rel_tolerance = 0;
  closest_points_reach_first(scene, mesh, x, y, z, sp, reach, options);
  parallel_blocks(x.size(), 4096, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo; i < hi; ++i) {
      const SurfacePoint& s = sp[i];
      if (s.where == Location::none) {
        out[i] = std::numeric_limits<double>::quiet_NaN();
        continue;
      }
      if (s.distance == 0) {
        out[i] = 0;
        continue;
      }
      const Vec3d normal = pseudo_normal(mesh, normals, s.face, s.where, s.index);
      const Vec3d d{x[i] - s.point[0], y[i] - s.point[1], z[i] - s.point[2]};
      out[i] = dot(d, normal) < 0 ? -s.distance : s.distance;
    }
  });
}

}  // namespace lode::kernels
