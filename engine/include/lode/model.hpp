// `lode model`: an orebody built from its interpretation data (Zhong et al. 2022, section 3.1 and
// 3.3-3.5): RBF interpolation (eqs. 1-5, linear polynomial term) of the constraints, made
// near-linear by a partition of unity of local fits (kernels/field/rbf_pou.hpp), evaluated only in
// a narrow band of an OpenVDB grid grown from the constraint points, iso-surface extraction, then
// the snapping pipeline (lode/snap.hpp) so the model passes exactly through its data.
//
// (Not to be confused with lode::Model in update.hpp, the resident mesh that serves updates.)
//
// Constraints:
//   - points: value 0; with a normal n (outward), also +offset at p + offset n and -offset at
//     p - offset n;
//   - lines: sampled every cell at most (points closer than half a cell to the previous sample are
//     left out of the fit, not out of the snap), value 0; a closed loop also gets in-plane normals
//     from its geometry: the outward normal t x n_plane at each sample (t the tangent, n_plane the
//     loop's plane normal, oriented by the loop's signed area so the normal points away from the
//     loop's interior; a loop inside another loop of the same plane is a hole and points the other
//     way), with the same +-offset values. Open lines give value-0 constraints only. Exact
//     duplicate lines (same points, either direction, any cyclic shift of a loop) are removed.
//   - boundaries: value 0 only (one-sided: nothing is said beyond them), then snapped and the
//     model clipped there (lode::clip).
// At least one point with a normal or one closed loop must say where the inside is.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "lode/control.hpp"
#include "lode/mesh.hpp"
#include "lode/points.hpp"

namespace lode {

struct ImplicitModelInput {
  PointSet points;       ///< constraint points, normals optional (outward)
  Polylines lines;       ///< non-boundary constraint polylines (section loops, ...)
  Polylines boundaries;  ///< boundary constraint polylines
};

struct ImplicitModelParams {
  double cell = 0;            ///< voxel side S, model units (> 0)
  double offset = -1;         ///< off-surface offset along normals, model units; negative: half a cell
  double snap_tolerance = -1; ///< d_max of the snap, model units; negative: two cells
  bool snap = true;           ///< snap the iso-surface to the points, lines and boundaries
  bool keep_left = false;     ///< boundaries: keep the left side instead of the right (see ClipParams)
  /// SnapParams::snap_fraction: small, because section loops have points far closer together
  /// than a cell near their crossings.
  double snap_fraction = 0.05;
  int band_half_width = 2;    ///< band half width, voxels
  std::size_t max_band_voxels = 60'000'000;
  // Partition of unity (see kernels/field/rbf_pou.hpp).
  uint32_t leaf_points = 40, min_points = 20, max_points = 320;
  double overlap = 1.5;
  /// Least reach of a patch beyond its octree leaf, in cells (the band around the data must be
  /// covered).
  double patch_margin_cells = 2;
  RunControl control;
};

struct ImplicitModelReport {
  std::size_t points = 0, points_with_normals = 0;
  std::size_t lines = 0, duplicate_lines = 0, loops = 0, hole_loops = 0, open_lines = 0;
  std::size_t repeated_points_removed = 0;
  std::size_t boundaries = 0;
  std::size_t constraints_on_surface = 0, constraints_off_surface = 0, constraints_merged = 0;
  double cell = 0, offset = 0;
  std::size_t patches = 0, octree_leaves = 0, grown_patches = 0, strided_patches = 0, largest_patch = 0;
  std::size_t lu_fallbacks = 0;  ///< patches solved by LU because the null-space Cholesky failed
  double mean_patch = 0;
  std::size_t band_voxels = 0;
  bool band_complete = true;  ///< false when the band stopped at max_band_voxels
  std::size_t isosurface_vertices = 0, isosurface_faces = 0;
  // Snap (when params.snap).
  bool snapped = false;
  double point_snap_ratio = 1, line_snap_ratio = 1, max_gap = 0, max_gap_left = 0, snap_tolerance = 0;
  std::vector<uint32_t> points_left, lines_left, boundaries_left;  ///< indices into the input (lines: after dedupe)
  std::size_t faces_clipped = 0;
  // Output.
  std::size_t output_vertices = 0, output_faces = 0;
  bool closed = false, manifold = false;
  std::size_t self_intersecting_pairs = 0;
  double volume = 0, area = 0;
  Timings timings_s;
};

struct ImplicitModelResult {
  Mesh mesh;
  ImplicitModelReport report;
  Polylines lines;  ///< the lines after duplicate removal (what was interpolated and snapped)
};

/// Builds the model. Throws InvalidInput naming the point, line (and its point) or parameter at
/// fault: non-finite coordinates or normals, zero normals, lines with too few points, closed loops
/// without area, no constraint saying where the inside is, a cell too small for the data.
ImplicitModelResult implicit_model(const ImplicitModelInput& input, const ImplicitModelParams& params);

}  // namespace lode
