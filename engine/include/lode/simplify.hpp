// `lode simplify`: constrained mesh simplification, the last stage of the update of Li et al.
// 2021 (section 2.5): "the triangular meshes around the control polyline were not simplified,
// while the remaining meshes were simplified by merging the fine meshes". Quadric-error edge
// collapse (Garland & Heckbert 1997) that keeps locked vertices bit for bit, keeps borders and
// creases, never breaks a closed manifold and never creates a self-intersection (exact tests).
//
// Locked (never moved, never removed): vertices within `lock_distance` of `lock_lines`, vertices
// on feature edges (dihedral angle above `feature_angle_deg`), border vertices (`lock_borders`)
// and the vertices of `lock_vertices`. An edge with one locked end may collapse into that end,
// which keeps its exact position; an edge with two locked ends never collapses.
//
// Targets: `target_faces`, or else `ratio` (output faces / input faces), and/or `max_error`; the
// simplification stops at whichever limit it meets first, or when no allowed collapse is left.
// The error of a collapse is the area-weighted RMS distance (model units) from the new vertex to
// the planes of the original faces merged into it (the normalised quadric error); it is not a
// Hausdorff bound, but the measured two-sided distance stays of the same order (see the tests).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "lode/control.hpp"
#include "lode/mesh.hpp"

namespace lode {

struct SimplifyParams {
  /// Stop at this many faces or fewer. 0: use `ratio`.
  std::size_t target_faces = 0;
  /// Used when target_faces is 0: stop at round(ratio * input faces). In [0, 1); 1 (the default)
  /// means no face target, so only max_error limits the simplification.
  double ratio = 1.0;
  /// Largest collapse error allowed, model units (infinite: none). At least one of target_faces,
  /// ratio < 1 and a finite max_error must be given.
  double max_error = std::numeric_limits<double>::infinity();
  /// Vertices within lock_distance (model units) of these polylines are locked.
  Polylines lock_lines;
  double lock_distance = 0;
  /// Edges whose faces turn by more than this (degrees) are features; their vertices are locked.
  /// 180 or more: no feature locks.
  double feature_angle_deg = 60;
  /// Lock border vertices (open meshes keep their outline exactly).
  bool lock_borders = true;
  /// Optional extra locks: empty, or one entry per input vertex (non-zero: locked).
  std::vector<uint8_t> lock_vertices;
  /// Refusal thresholds of a collapse (see kernels/simplify/qem.hpp).
  double max_normal_turn_deg = 90;
  double min_quality = 0.1;
  /// Test moved faces exactly for self-intersections (off: faster, no guarantee).
  bool check_self_intersections = true;
  RunControl control;
};

struct SimplifyReport {
  std::size_t input_vertices = 0, input_faces = 0, output_vertices = 0, output_faces = 0;
  std::size_t target_faces = 0;      ///< the face target used (0: none, max_error only)
  bool target_reached = false;       ///< output_faces <= target_faces (true when there is none)
  std::size_t faces_reoriented = 0;  ///< input faces turned to unify mixed face order first
  std::size_t locked_vertices = 0;   ///< union of the locks below
  std::size_t locked_by_lines = 0, locked_features = 0, locked_borders = 0, locked_given = 0;
  std::size_t frozen_vertices = 0;   ///< kept because their edges are non-manifold or degenerate
  std::size_t collapses = 0;
  std::size_t refused_link = 0, refused_flip = 0, refused_quality = 0, refused_self_intersection = 0;
  std::size_t refused_error = 0;     ///< vertices left whose cheapest collapse exceeds max_error
  /// Collapses shown free of self-intersections by the one-sheet proof instead of being tested.
  std::size_t self_intersection_proofs = 0;
  std::size_t rounds = 0;
  double max_error = 0;              ///< largest collapse error made, model units
  Timings timings_s;
};

struct SimplifyResult {
  Mesh mesh;
  /// Per input vertex: the output vertex it is or was merged into (0xFFFFFFFF: in no output
  /// face). Locked vertices map to output vertices at bit-identical positions.
  std::vector<uint32_t> vertex_map;
  SimplifyReport report;
};

/// Simplifies `mesh`. Throws InvalidInput for an unusable mesh or parameters (no target, a
/// ratio outside [0, 1], a negative distance, a lock mask of the wrong size, malformed lock
/// polylines) and Cancelled when the control's flag is raised.
SimplifyResult simplify(const Mesh& mesh, const SimplifyParams& params);

}  // namespace lode
