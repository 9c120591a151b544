// `lode snap` and `lode clip`: exact feature snapping and boundary clipping (Zhong et al. 2022,
// sections 3.3-3.5), made exact where the paper was not: every constraint inside the snap
// tolerance d_max ends with its points as mesh vertices at their coordinates and its segments
// as chains of mesh edges (zero gap); the rest is left and listed.
//
// Snapping reuses the update machinery (projection, embedding of the projective polylines by
// face/edge splits along the pseudo-cut, and a small constrained Laplacian relaxation around the
// snapped vertices so no triangle flips) instead of deleting the projective neighbourhood and
// re-triangulating it between polylines: the embedding keeps the surface as it was, so the
// re-meshing cannot self-intersect. Clipping labels the faces on each side of the snapped
// boundary and keeps one side, spreading the labels by breadth-first search (section 3.5).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lode/control.hpp"
#include "lode/mesh.hpp"
#include "lode/points.hpp"

namespace lode {

struct SnapInput {
  PointSet points;      ///< constraint points
  Polylines lines;      ///< non-boundary constraint polylines
  Polylines boundaries; ///< boundary constraint polylines (snapped like lines, then clipped at)
};

struct SnapParams {
  /// d_max, model units: constraints farther from the mesh are left. Negative: half the mesh's
  /// mean edge length, as the paper advises.
  double tolerance = -1;
  /// Ring radius of the relaxation around snapped vertices (constraints lie within d_max, half
  /// an edge, so two rings spread the move without reaching far).
  uint32_t rings = 2;
  /// Clip at the boundaries after snapping them (`lode snap --boundary` does; `lode clip` always).
  bool clip = true;
  /// Keep the left side of each boundary instead of the right (see ClipParams).
  bool keep_left = false;
  /// Leave out (and list) lines whose projective polylines cannot be laid one-to-one instead
  /// of failing the whole snap (reconstruction uses this for its many small feature lines).
  bool drop_conflicting = false;
  /// Fraction of the local edge length within which a projected constraint point snaps to an
  /// existing vertex instead of splitting (UpdateParams::snap_fraction). Data with points much
  /// closer together than an edge (real section loops, 5 mm apart near their crossings) needs
  /// it small, or two of them land on one vertex and conflict.
  double snap_fraction = 0.15;
  /// UpdateParams::remesh_grade_floor: how small the triangles beside control points close
  /// together may be made, as a fraction of the target edge.
  double grade_floor = 1.0 / 16;
  RunControl control;
};

struct SnapReport {
  std::size_t input_faces = 0, faces_after_snap = 0, faces_after_clip = 0, output_vertices = 0;
  std::size_t points = 0, points_snapped = 0;
  std::size_t lines = 0, lines_snapped = 0;
  std::size_t boundaries = 0, boundaries_snapped = 0;
  std::vector<uint32_t> points_left, lines_left, boundaries_left;  ///< input indices
  double point_snap_ratio = 1, line_snap_ratio = 1;
  double tolerance = 0;
  double max_gap = 0;       ///< largest distance of a snapped constraint's points and segment middles to the output
  double max_gap_left = 0;  ///< largest distance of a left constraint to the output
  double min_angle_new_deg = 180;  ///< smallest angle among the faces the snap created
  std::size_t faces_clipped = 0;
  bool output_closed = false, output_manifold = false;
  std::size_t self_intersecting_pairs = 0;
  Timings timings_s;
};

struct SnapResult {
  Mesh mesh;
  SnapReport report;
};

SnapResult snap(const Mesh& mesh, const SnapInput& input, const SnapParams& params = {});

struct ClipParams {
  /// A boundary's direction decides the kept side: walking along it on the surface seen from
  /// outside (faces counter-clockwise), the kept faces are on the right, where the paper's
  /// n_p = l' x n points (its eq. 6). keep_left keeps the other side.
  bool keep_left = false;
  RunControl control;
};

struct ClipReport {
  std::size_t input_faces = 0, output_faces = 0, faces_removed = 0, boundary_edges = 0;
  Timings timings_s;
};

/// Clips `mesh` at boundary polylines that are already chains of its edges (snapped). A
/// boundary must be closed, or open with both ends on the mesh border; an open boundary ending
/// inside the mesh, a self-crossing boundary or one that is not made of mesh edges is an
/// InvalidInput naming it.
Mesh clip(const Mesh& mesh, const Polylines& boundaries, const ClipParams& params, ClipReport& report);

}  // namespace lode
