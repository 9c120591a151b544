// Embedding of the projective polylines into the mesh (Li et al. 2021 section 2.3, made exact
// and unconditional): every control point becomes a mesh vertex (the paper's three cases,
// Figure 4: at a vertex, on an edge, inside a face) and every control segment a chain of mesh
// edges, whatever the triangles (needles, slivers, fans of hundreds of faces, triangles much
// larger or smaller than the sample interval).
//
// Method: (1) each control point's projection is placed on the input mesh (snapped to a vertex
// or an edge within snap_fraction of its face's size, one-to-one: a point whose place another
// control point already has takes its exact projection, or a place on the traced path between
// its neighbours); (2) between consecutive control points the surface is traced, on the input
// mesh, along its normal section (the plane through the two projections that holds the
// surface normal there; each vertex's side of it evaluated once, a vertex on the plane counting
// as above it, so the trace never branches), giving the projective polyline as points on edges;
// a trace that does not arrive falls back to a shortest edge path; (3) every face the
// projective polylines touch is triangulated anew in its own plane, a constrained Delaunay
// triangulation (exact orient2d) of its corners, the points on its edges (shared with the face
// beyond, so no T-junction) and inside it, with the projective polylines as constraints; (4)
// the chains are read off the constraints, each chain vertex given a target on its control
// segment by arc length.
//
// Where two projective polylines cross on the mesh although the control polylines do not meet
// (a cross-section and a long-section digitised separately), the crossing becomes one shared
// node whose target is the midpoint of the closest points of the two control segments (or, with
// `priority`, the point of the polyline given first); each such merge is reported with the gap
// it closed, and gaps above max_merge_gap are refused as conflicts.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "kernels/core/mesh_view.hpp"
#include "kernels/edit/edit_mesh.hpp"
#include "kernels/spatial/scene.hpp"

namespace lode::kernels {

struct EmbedParams {
  /// Fraction of the local face size within which a control point's projection is snapped to
  /// an existing vertex or edge instead of making slivers.
  double snap_fraction = 0.15;
  /// A traced crossing this close to an end of its edge (fraction of the edge; never more than
  /// a fifth of the traced distance) goes through that vertex instead of making a needle.
  double cut_snap_fraction = 0;
  /// Crossings of projective polylines whose control polylines are farther apart than this are
  /// refused (a conflict) instead of merged into one node.
  double max_merge_gap = std::numeric_limits<double>::infinity();
  /// A merged node goes onto the polyline given first (lower index) instead of the midpoint.
  bool priority = false;
  /// Control points closer than this many face sizes (along the polyline) to the previous
  /// anchor are placed on the traced path between anchors instead of by their own projection.
  /// 0: every point is an anchor.
  double anchor_spacing = 0.75;
  /// Between two anchors, a control point farther than this many face sizes from the chord
  /// joining them becomes an anchor too (Douglas-Peucker): a wavy line digitised finer than the
  /// mesh keeps its shape in the path, so its deferred points move little to their places.
  double anchor_deviation = 0.01;
  /// Bound on one trace, in faces crossed.
  std::size_t max_trace_steps = 100000;
};

struct EmbedConflict {
  uint32_t polyline = 0;  ///< control polyline whose chain could not be laid
  uint32_t segment = 0;   ///< its segment (from point `segment` to the next)
  uint32_t other_polyline = 0;
  std::string what;
};

/// A crossing of two projective polylines made one node.
struct EmbedMerge {
  uint32_t polyline = 0, segment = 0, other_polyline = 0, other_segment = 0;
  std::array<double, 3> at{0, 0, 0};  ///< the node's target
  double gap = 0;                     ///< distance between the two control segments there
};

struct EmbedResult {
  std::vector<uint32_t> control_vertex;  ///< per control point: its mesh vertex
  std::vector<uint32_t> chain;           ///< every chain vertex once (control vertices included), in order laid
  std::vector<double> target;            ///< 3 per chain vertex: where it must go
  std::vector<uint32_t> chain_polyline;  ///< per chain vertex: the control polyline it belongs to (first one)
  std::vector<uint64_t> chain_edges;     ///< edges laid by chains, (min id << 32 | max id), sorted
  std::size_t face_splits = 0;           ///< faces triangulated anew
  std::size_t edge_splits = 0;           ///< points placed on input edges
  std::size_t snapped_to_vertex = 0;     ///< control points placed at an input vertex
  std::size_t shared_vertices = 0;       ///< chain vertices met by several chains with one target
  std::size_t separated_faces = 0;       ///< faces with three chain vertices split apart
  std::size_t walk_fallbacks = 0;        ///< segments joined by a shortest edge path instead of the trace
  std::size_t deferred_points = 0;       ///< control points placed on the traced path between their neighbours
  std::vector<EmbedMerge> merges;
  std::vector<EmbedConflict> conflicts;
};

/// Embeds control polylines `lines` into `m` (`key`: per point, non-zero for key nodes; may be
/// empty), given each control point's projection `proj` on the mesh as passed in. Control points
/// with bit-identical coordinates (crossings made shared nodes by preprocessing) share one
/// vertex. Precondition: every proj[i].where != Location::none.
EmbedResult embed_polylines(EditMesh& m, const PolylinesView& lines, std::span<const uint8_t> key,
                            std::span<const SurfacePoint> proj, const EmbedParams& params);

}  // namespace lode::kernels
