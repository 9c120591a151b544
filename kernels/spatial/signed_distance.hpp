// Signed distance from points to a triangle surface: the closest point comes from the Embree
// scene (Scene::closest_points, recomputed in double), the sign from the angle-weighted
// pseudo-normal of the feature that point lies on (Baerentzen & Aanaes, "Signed distance
// computation using the angle weighted pseudonormal", IEEE TVCG 11(3), 2005): the face normal
// inside a face, the sum of the two unit face normals on a manifold edge, the angle-weighted
// sum of the incident unit face normals at a vertex. With those normals the sign is right for
// every point of a closed, consistently oriented surface, also where the closest point is on an
// edge or a vertex, which a plain face-normal test gets wrong on convex and concave creases.
//
// Positive is on the side the faces face (outside, for a surface counter-clockwise seen from
// outside). A point on the surface gets exactly 0.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "kernels/core/huge_page_allocator.hpp"
#include "kernels/core/mesh_view.hpp"
#include "kernels/geometry/vec3.hpp"
#include "kernels/spatial/scene.hpp"
#include "kernels/topology/corner_table.hpp"

namespace lode::kernels {

/// The normals the sign test needs, built once per surface. Short-lived and written whole, so
/// on huge pages; `opp` is a view of the corner table's (which must outlive the normals).
struct PseudoNormals {
  std::vector<Vec3d, HugePageAllocator<Vec3d>> face;    ///< unit normal per face (zero for degenerate faces)
  std::vector<Vec3d, HugePageAllocator<Vec3d>> vertex;  ///< angle-weighted sum of incident unit face normals (not normalised)
  std::span<const uint32_t> opp;  ///< the corner table's opp: the face across each edge
};

/// Pseudo-normals of `mesh`, viewing `ct.opp` (orient it consistently first, kernels::orient_consistently, when
/// its faces may be in mixed order: across a flipped edge the face normal alone decides).
/// Deterministic: per-vertex sums run over each vertex's corners in increasing order.
PseudoNormals build_pseudo_normals(const MeshView& mesh, const CornerTable& ct, const VertexCorners& vc);

/// The pseudo-normal of the feature a closest point lies on: the face's unit normal inside it,
/// the sum of its two faces' normals on edge `index` (corner index to index+1), the vertex's
/// angle-weighted normal at corner `index`. Not normalised; only its direction counts.
Vec3d pseudo_normal(const MeshView& mesh, const PseudoNormals& normals, uint32_t face, Location where, uint8_t index);

/// Signed distance of each query point (x[i], y[i], z[i]) to the surface -> out[i].
/// `reach`: where the points are known to lie mostly within this distance of the surface, the
/// search is bounded by it first (several times faster), then repeated without a bound for the
/// points beyond it; the answers are the same. Preconditions: `scene` was built from `mesh`,
/// `normals` from `mesh`, out.size() == x.size().
void signed_distances(const MeshView& mesh, const Scene& scene, const PseudoNormals& normals,
                      std::span<const double> x, std::span<const double> y, std::span<const double> z,
                      std::span<double> out, double reach = std::numeric_limits<double>::infinity());

}  // namespace lode::kernels
