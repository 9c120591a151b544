// `lode update`: local dynamic updating of an orebody model from control polylines (Li et al.
// 2021, section 2), made exact: the updated mesh passes through every control point (each is a
// mesh vertex) and along every control segment (a chain of mesh edges), vertices outside the
// region of interest keep their bits, and a closed manifold stays a closed manifold.
//
// Stages: preprocess the polylines -> project control points (deformation points) -> embed the
// projective polylines as vertices and edges -> deformation neighbourhood (ROI, ring radius
// r_def) -> constrained Laplacian deformation -> validity check of the ROI.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lode/control.hpp"
#include "lode/mesh.hpp"

namespace lode {

enum class Energy : uint8_t {
  laplacian,    ///< keeps the differential coordinates of the free vertices (membrane)
  bilaplacian,  ///< thin plate: smoother falloff at the ROI border, about 3x the solve time
};
enum class Weights : uint8_t { uniform, cotangent };

struct UpdateParams {
  /// d_sam in model units (metres): control polylines are resampled at this interval.
  /// 0: the mesh's mean edge length.
  double sample_interval = 0;
  /// Douglas-Peucker tolerance (model units): processed lines stay this close to the drawn ones.
  double simplify_tolerance = 0.001;
  /// Turning angle (degrees) above which a polyline vertex is a corner and kept exactly.
  double corner_angle_deg = 30;
  /// Distance (model units) within which control polylines cross or touch each other: they are
  /// joined at a shared node by preprocessing. Negative: 2% of the mesh's mean edge length.
  /// When >= 0 it is also the largest gap a crossing found on the mesh may close (below).
  double crossing_tolerance = -1;
  /// Where two control polylines' images cross on the mesh although the lines do not meet (a
  /// cross-section and a long-section digitised separately), the crossing becomes one shared
  /// node; gaps above this (model units) are refused with ConstraintError naming both lines.
  /// Infinity (the default): always merge, unless crossing_tolerance >= 0 sets it.
  double max_crossing_gap = std::numeric_limits<double>::infinity();
  /// A merged node goes onto the polyline given first instead of the midpoint of the two.
  bool crossing_priority = false;
  /// Projection direction: unset = closest point; set = nearest hit along +-direction
  /// (falling back to the closest point where nothing is hit).
  std::optional<std::array<double, 3>> direction;
  /// Control points farther than this from the mesh (model units) fail the update.
  double max_distance = std::numeric_limits<double>::infinity();
  /// Ring radius r_def of the deformation neighbourhood (in edge rings from the chains).
  uint32_t rings = 8;
  /// Grow the ring radius with the distance between a control point and the mesh: each chain
  /// vertex spreads rings + ceil(adaptive_factor * distance / mean edge length) rings.
  bool adaptive_rings = false;
  double adaptive_factor = 1.0;
  /// Optional per-vertex masks (empty, or one entry per input vertex): non-zero in `force_in`
  /// puts a vertex in the ROI, non-zero in `force_out` keeps it out (it then never moves).
  std::vector<uint8_t> force_in, force_out;
  Energy energy = Energy::laplacian;
  Weights weights = Weights::cotangent;
  /// Fraction of the local edge length within which projections and cut crossings snap to an
  /// existing vertex instead of making slivers.
  double snap_fraction = 0.15;
  /// Check the ROI's faces against the whole mesh for self-intersections, and repair what is
  /// found by relaxing the free ROI vertices around it (up to `repair_rounds` rounds; 0: only
  /// report).
  bool check_self_intersections = true;
  /// Remesh the ROI locally before the deformation and again after it (split long edges toward
  /// the control lines' point spacing, flip, relax tangentially back onto the surface; the
  /// chains and everything outside the ROI untouched), so the solve works on well-shaped
  /// triangles and the output has them. false: deform the mesh as the embedding leaves it.
  bool remesh = true;
  /// In the remesh before the solve, collapse the needles the embedding made beside its chains
  /// (only vertices the update itself made are removed, so the input's vertex ids stay; a chain
  /// vertex collapses along its chain or hands its place to a free neighbour).
  bool remesh_collapse = true;
  /// The remesh's target edge is graded down, beside two control points closer together than
  /// it, to their distance, but not below this fraction of it, so the triangles beside a short
  /// control segment are small rather than needles. 1: one target everywhere. Reconstruct's
  /// feature snap asks 0.5 (its feature lines are far denser than the edge it makes).
  double remesh_grade_floor = 1.0 / 16;
  /// Model::update only: keep a result that is not valid (self-intersections left, a chain off
  /// its line, the surface opened) in the model and report it. false (the default for a
  /// resident model): such an update is rolled back and throws ConstraintError naming what is
  /// wrong, so a model serving many edits never carries a defect into the next one. The
  /// one-shot update() always keeps it (the command writes it for inspection and exits 1).
  bool keep_invalid = false;
  int repair_rounds = 6;
  /// One-shot update() only: after the deformation, simplify to this fraction of the faces
  /// (Li et al. 2021 section 2.5) with everything within `simplify_lock_distance` of the control
  /// polylines locked. 1: no simplification.
  double simplify_ratio = 1.0;
  /// Model units; negative: twice the mean edge length.
  double simplify_lock_distance = -1;
  RunControl control;
};

/// A crossing of two control polylines' images on the mesh, made one node.
struct CrossingMerge {
  uint32_t polyline = 0, segment = 0, other_polyline = 0, other_segment = 0;  ///< input polylines, segments
  std::array<double, 3> at{0, 0, 0};  ///< where the node goes
  double gap = 0;                     ///< the distance between the two lines there (model units)
};

/// Smallest angles of a set of faces: the smallest, and how many fall in
/// [0, 5), [5, 10), [10, 20), [20, 30), [30, 45), [45, 60] degrees.
struct AngleHistogram {
  std::size_t faces = 0;
  double min_angle_deg = 180;
  std::array<std::size_t, 6> histogram{};
  /// Share of the faces whose every angle is at least 20 degrees (1 when there are none).
  [[nodiscard]] double share_at_least_20() const {
    return faces ? static_cast<double>(histogram[3] + histogram[4] + histogram[5]) / static_cast<double>(faces) : 1.0;
  }
};

struct UpdateReport {
  std::size_t input_vertices = 0, input_faces = 0, output_vertices = 0, output_faces = 0;
  std::size_t faces_reoriented = 0;     ///< faces of the input turned to unify mixed face order
  std::size_t polylines = 0;            ///< control polylines after preprocessing
  std::size_t input_polylines = 0, duplicate_polylines_removed = 0, repeated_points_removed = 0;
  /// Polylines left out as degenerate: fewer than 2 distinct points (3 closed), or a closed one
  /// within the crossing tolerance of its first point (a point at that scale).
  std::size_t degenerate_polylines_removed = 0;
  std::size_t crossings = 0;
  std::vector<CrossingMerge> crossing_merges;  ///< crossings found on the mesh and merged
  double max_crossing_gap = 0;                 ///< the largest gap one of them closed
  std::size_t samples = 0;              ///< control points after preprocessing
  std::size_t deformation_points = 0;   ///< distinct mesh vertices matched to control points
  std::size_t chain_vertices = 0;       ///< vertices on the projective polylines (targets)
  std::size_t face_splits = 0, edge_splits = 0, snapped_to_vertex = 0, walk_fallbacks = 0;
  std::size_t roi_vertices = 0, roi_components = 0;
  std::size_t remesh_splits = 0, remesh_flips = 0, remesh_moves = 0, remesh_collapses = 0, remesh_apex_snaps = 0,
              remesh_slides = 0;  ///< the ROI's local remesh
  double roi_min_angle_before_deg = 0, roi_min_angle_after_deg = 0;   ///< smallest angle around the ROI
  /// The faces the update replaced or moved, as they were (before) and the faces it created or
  /// moved, as they are (after).
  AngleHistogram quality_before, quality_after;
  /// The measure of quality kept: the faces the update created (new, or re-made from
  /// other vertices), as they are; and of the input faces it only moved, how many it took from
  /// every angle >= 20 degrees to below 20, and from >= 5 to below 5 (moved faces that were
  /// already below are the input's own).
  AngleHistogram quality_created;
  /// Of the created faces under 20 (under 5) degrees, those "where the input already had such
  /// faces": an input vertex of the face had, in the input, a face whose smallest angle was no
  /// larger than this one's (the update made nothing worse there than what was there).
  std::size_t created_below_20_inherited = 0, created_below_5_inherited = 0;
  /// The quality line: the share of the created faces with every angle >= 20 degrees,
  /// the inherited ones aside; and the created faces under 5 degrees that are not inherited.
  [[nodiscard]] double created_share_at_least_20_except_inherited() const {
    const std::size_t low = quality_created.histogram[0] + quality_created.histogram[1] + quality_created.histogram[2];
    return quality_created.faces
               ? 1.0 - static_cast<double>(low - created_below_20_inherited) / static_cast<double>(quality_created.faces)
               : 1.0;
  }
  [[nodiscard]] std::size_t created_below_5_not_inherited() const {
    return quality_created.histogram[0] - created_below_5_inherited;
  }
  std::size_t moved_faces_made_below_20 = 0, moved_faces_made_below_5 = 0;
  double deform_assemble_s = 0, deform_factor_s = 0, deform_solve_s = 0;  ///< inside the deform stage (factor/solve summed over components)
  std::size_t deform_solver_bytes = 0;  ///< the ROI solver's systems and factors (kernels::DeformStats::solver_bytes)
  std::size_t vertices_moved = 0;
  double max_displacement = 0;
  double max_projection_distance = 0;   ///< farthest control point from the input mesh
  double max_snap_gap = 0;              ///< farthest control-polyline point (vertices and along segments) from the output
  /// max_snap_gap is within rounding (1e-6 of the model's diagonal) of zero, or of half the
  /// largest gap a reported crossing merge closed: every control segment lies on the output.
  bool segments_covered = false;
  double snap_ratio = 0;                ///< share of control points that are output vertices
  double volume_before = 0, volume_after = 0;
  double sample_interval = 0, mean_edge_length = 0;
  uint32_t rings = 0;
  std::string energy, weights, solver;
  bool output_closed = false, output_manifold = false;
  std::size_t self_intersections_found = 0;  ///< pairs involving ROI faces after the deformation
  std::size_t self_intersections_fixed = 0;  ///< of those, removed by the local repair
  std::size_t vertices_relaxed = 0;          ///< vertex moves made by the local repair
  std::size_t edges_flipped = 0;             ///< edges the local repair flipped
  std::size_t self_intersecting_pairs = 0;   ///< pairs involving ROI faces, in the output
  std::size_t degenerate_faces = 0;          ///< ROI faces with exactly collinear corners, in the output
  bool output_valid = false;
  /// Simplification after the update (update() with simplify_ratio < 1).
  bool simplified = false;
  std::size_t simplify_faces_before = 0, simplify_locked_vertices = 0;
  double simplify_max_error = 0;
  Timings timings_s;
};

struct UpdateResult {
  Mesh mesh;
  UpdateReport report;
};

/// One-shot update of `mesh` from `polylines`. Throws InvalidInput for unusable input (not a
/// triangle mesh, non-finite coordinates, no control points) and ConstraintError when control
/// points cannot be matched (farther than max_distance, or projective polylines that would
/// cross), naming the polyline and point; nothing is returned then.
UpdateResult update(const Mesh& mesh, const Polylines& polylines, const UpdateParams& params = {});
/// The same, taking the mesh over instead of copying it (one mesh fewer at the peak).
UpdateResult update(Mesh&& mesh, const Polylines& polylines, const UpdateParams& params = {});

/// A resident model for servers applying many updates to one orebody: the mesh, its corner
/// table and its spatial index are built once and patched after each update. A mesh whose
/// faces come in mixed order is unified (each component turned consistently, closed ones
/// outward) on construction; the first update reports how many faces were turned.
class Model {
 public:
  explicit Model(Mesh mesh);
  ~Model();
  Model(Model&&) noexcept;
  Model& operator=(Model&&) noexcept;

  /// Updates the resident mesh in place. On any exception the model is unchanged.
  UpdateReport update(const Polylines& polylines, const UpdateParams& params = {});
  [[nodiscard]] const Mesh& mesh() const;
  /// Moves the mesh out; the model is empty afterwards.
  Mesh release();

 private:
  friend struct ModelAccess;  // the engine's other pipelines (snap) drive the same machinery
  struct Impl;
  Model(Mesh mesh, bool one_shot);  // one_shot: a spatial index fast to build (ModelAccess::one_shot)
  std::unique_ptr<Impl> impl_;
};

}  // namespace lode
