// Constrained quadric-error edge-collapse simplification (M. Garland & P. S. Heckbert, "Surface
// Simplification Using Quadric Error Metrics", SIGGRAPH 1997), the last stage of Li et al. 2021
// section 2.5: the mesh is coarsened away from the control polylines while what is locked stays
// bit for bit.
//
// Quadrics: every vertex starts with the area-weighted plane quadrics of its faces, plus
// constraint planes (through the edge, perpendicular to the surface; weight constraint_weight *
// edge length^2) for every border edge and every feature edge (dihedral angle above
// feature_angle_deg), so borders and creases resist being moved off their lines. A collapse
// (u, v) -> p costs E(p) = (Q_u + Q_v)(p) / (W_u + W_v): the area-weighted mean squared distance
// of p to the planes of the original faces merged into the pair (W = their area), in model units
// squared. `max_error` bounds sqrt(E) (a distance, model units) for every collapse made.
//
// Position: the quadric optimum when its 3x3 system is well conditioned (det > 1e-3 (trace/3)^3)
// and within two edge lengths of the edge, else the minimum of the quadric on the segment
// [u, v] (which covers the endpoints and the midpoint); whichever costs less.
//
// Locks. A locked vertex never moves and is never removed: an edge with one locked end collapses
// into the locked end (p = its position, bit for bit); an edge with two locked ends never
// collapses. Vertices the kernel cannot handle safely are frozen the same way and are not even
// collapse targets: vertices on non-manifold, inconsistently oriented or degenerate edges, and
// non-manifold (pinched) vertices. Borders: an edge with exactly one border end collapses into
// that end (refused when the interior end is locked); an interior edge joining two border
// vertices never collapses (it would pinch the surface).
//
// A collapse is refused when
//   * link: the common neighbours of its ends are not exactly the edge's opposite vertices (one
//     for a border edge), an opposite vertex would be left with fewer than 3 faces (1 on a
//     border), or a lone triangle would vanish;
//   * flip: a face around the edge turns its normal by more than max_normal_turn_deg;
//   * quality: a new face is degenerate (zero area) or its quality 4 sqrt(3) area / (sum of
//     squared edge lengths) falls below min_quality and below the worst face it replaces;
//   * self_intersection: a moved face would intersect a face near it improperly (exact
//     faces_intersect_improperly of kernels/geometry/tri_tri_intersect.hpp; see below);
//   * error: sqrt(E) > max_error (counted as vertices left whose cheapest collapse is too dear).
//
// Parallel scheme (deterministic: the same bits with 1 or N threads). Rounds: every vertex keeps
// its cheapest collapse (costs are cached per edge and recomputed only where a quadric changed);
// candidates are ranked by (cost, vertex id); a serial greedy pass picks, in rank order,
// collapses whose ends lie outside the one-rings of the ends already picked (so two picked
// edges are at least two edges apart) and that share no opposite vertex with them, up to an
// error goal (1.5x the cost at the goal's rank, after meshoptimizer) while the picks remove
// fewer faces than the round's face goal, and then on as spares (to twice the goal and at least
// 512 collapses more, whatever their cost). The picked collapses are checked in parallel against
// the mesh as it is at the start of the round (their checks read only their own
// neighbourhoods, which no other picked collapse changes); the valid ones are applied in rank
// order until the goal is reached (spares past it are deferred: no check depends on a
// worse-ranked collapse, so leaving some out is safe), in parallel (their writes never overlap;
// a shared neighbour's counters are updated atomically). The spares keep the last rounds from
// removing a handful of faces each (1M -> 100k with locks took 46 rounds, 25 of them for the
// last 1,040 faces; now 21). Self-intersections: each collapse's moved faces are tested exactly
// against the faces near them, found through a uniform grid of face boxes built whole every
// round (cells of about three current edge lengths; 16-byte entries with the box quantised
// to its cell; a box narrower than 0.9 cell has one entry, in the cell of its low corner,
// and queries start a cell early; wider ones have one per cell they meet); pairs sharing a
// vertex whose new star provably embeds in a coordinate projection (all faces of one
// orientation, winding number one) are proper and skipped. The grid also holds every checked
// collapse's moved faces as pending entries, and each collapse is also tested against the
// pending faces of the better-ranked collapses of its round (applied or not), so collapses
// applied together never intersect each other either. Most collapses skip those tests: the
// one-sheet proof (qem.cpp, one_sheet) shows from per-cell keys of the same grid (the sheet of
// every face with an entry there, and which way they all face along each axis) that the
// surface around the collapse is a single sheet of a closed embedded component over the axis
// its new star projects on, which the new star cannot cross; the verdict is the one the tests
// would give (a component with a border, a defect or a self-intersection of its own, checked
// once at setup, is never proved so). Refused vertices try
// their next-cheapest edge (up to three) until their neighbourhood changes. The serial pick
// leaves the other threads idle, so they meanwhile start the round's grid (the live faces and
// their keys) and plan the picked collapses, a chunk at a time. When fewer than half the vertex slots are live, the live vertices and faces are
// renumbered densely in their order (every rule that compares ids sees the same order, so the
// output is the same bits): the later rounds' scattered reads then hit fewer cache lines.
//
// Mine coordinates: quadrics and costs work relative to the bounding-box centre in double; the
// exact tests and the outputs use world coordinates (new positions are rounded once).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "kernels/core/checkpoint.hpp"
#include "kernels/core/mesh_view.hpp"
#include "kernels/topology/corner_table.hpp"

namespace lode::kernels {

struct QemParams {
  /// Stop once the mesh has at most this many faces. 0: no face count target (see target_ratio).
  std::size_t target_faces = 0;
  /// Used when target_faces is 0: target = round(ratio * faces) for 0 <= ratio < 1; otherwise no
  /// face target (then max_error alone limits the simplification).
  double target_ratio = 1.0;
  /// Largest collapse error sqrt(E) allowed, model units (see the top of this file).
  double max_error = std::numeric_limits<double>::infinity();
  /// A face around a collapsed edge may turn its normal by at most this much (degrees).
  double max_normal_turn_deg = 90.0;
  /// Faces of lower quality (1 for equilateral) are refused unless no worse than what they replace.
  double min_quality = 0.1;
  /// Edges whose faces meet at a dihedral angle above this (degrees) get constraint planes.
  double feature_angle_deg = 60.0;
  /// Weight of border and feature constraint planes, times the squared edge length.
  double constraint_weight = 10.0;
  /// Test moved faces exactly against nearby faces (off: faster, no guarantee).
  bool check_self_intersections = true;
  /// Spare collapses the grid test where the one-sheet proof holds (see qem.cpp); the verdicts,
  /// and so the output, are the same bits either way (off: for tests and measurements).
  bool one_sheet_proof = true;
  /// Renumbers the live vertices and faces densely (in their order) when fewer than half the
  /// vertex slots are live, so the later rounds' scattered reads hit fewer cache lines; the
  /// output is the same bits either way (off: for tests and measurements).
  bool compact = true;
  std::size_t max_rounds = 10000;
  /// When set and raised, the kernel stops at the next round and reports cancelled = true.
  const std::atomic<bool>* cancel = nullptr;
  /// Polled between the setup's passes and at each round (its stop throws), told the share of
  /// the faces to remove that are gone (with a face target; else nothing).
  const Checkpoint* checkpoint = nullptr;
};

struct QemStats {
  std::size_t input_vertices = 0, input_faces = 0, output_vertices = 0, output_faces = 0;
  std::size_t target_faces = 0;         ///< the face goal used (0: none)
  std::size_t locked_vertices = 0;      ///< input vertices with a lock flag
  std::size_t frozen_vertices = 0;      ///< unlocked vertices frozen by the kernel (see above)
  std::size_t collapses = 0;            ///< collapses kept in the output
  std::size_t refused_link = 0, refused_flip = 0, refused_quality = 0, refused_self_intersection = 0;
  std::size_t refused_error = 0;        ///< vertices whose cheapest collapse exceeds max_error at the end
  std::size_t rounds = 0;
  std::size_t one_sheet_proofs = 0;     ///< collapses proved free of self-intersections without the grid test
  std::size_t compactions = 0;          ///< times the live vertices and faces were renumbered densely
  double max_error = 0;                 ///< largest sqrt(E) of the collapses kept, model units
  bool cancelled = false;
  double seconds_setup = 0, seconds_rounds = 0, seconds_output = 0;
  /// Inside the rounds: ranking and picking, local checks, grid upkeep, self-intersection tests,
  /// applying the collapses and refreshing costs.
  double seconds_select = 0, seconds_check = 0, seconds_grid = 0, seconds_self_intersection = 0, seconds_apply = 0;
};

struct QemResult {
  std::vector<double> x, y, z;    ///< output vertex positions, world coordinates
  std::vector<uint32_t> tri;      ///< 3 output vertex ids per face, in input face order
  /// Per input vertex: the output vertex it became or was merged into; kNoVertex (0xFFFFFFFF)
  /// for vertices in no output face. Output vertices keep the order of their input ids.
  std::vector<uint32_t> vertex_map;
  QemStats stats;
};

/// Connectivity of the input that a caller already has (both built from mesh.tri), so the
/// kernel does not build it again. The kernel copies what it patches, or, given `spent` (the
/// same table, which the caller no longer needs), moves its opp and vcorner arrays out.
struct QemTopology {
  const CornerTable* corner_table = nullptr;
  const VertexCorners* vertex_corners = nullptr;
  CornerTable* spent = nullptr;
};

/// Simplifies `mesh` (world coordinates) by constrained edge collapses. `locked` is empty or has
/// one entry per vertex (non-zero: locked). Input faces with out-of-range ids, and meshes of
/// 2^27 faces or more (the face grid packs ids in 27 bits), are precondition violations (the
/// engine validates); defective input (borders, non-manifold
/// edges, mixed orientation) is handled by freezing what cannot be collapsed safely.
QemResult simplify_qem(const MeshView& mesh, std::span<const uint8_t> locked, const QemParams& params = {},
                       const QemTopology* topology = nullptr);

}  // namespace lode::kernels
