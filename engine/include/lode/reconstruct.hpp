// `lode reconstruct`: rebuilds an orebody wireframe into a uniform, good mesh with facets of
// side about l_rec while keeping its features (Li et al. 2021 section 2.2): a signed distance
// band on an OpenVDB grid (exact distances from the triangles, kernels/field/band_distance; the
// sign from the pseudo-normal at each voxel's closest face for a valid closed input, else from
// generalized winding numbers, so holes, non-manifold edges and self-intersections of real
// wireframes do not break it), iso-surface extraction, snapping to the input's feature lines and corners (creases stay
// sharp), then tangential relaxation and valence-improving flips with every vertex projected
// back onto the input surface.
#pragma once

#include <array>
#include <cstddef>
#include <string>

#include "lode/control.hpp"
#include "lode/mesh.hpp"

namespace lode {

struct ReconstructParams {
  double edge = 0;               ///< l_rec, model units (> 0)
  double feature_angle_deg = 40; ///< dihedral angle above which an input edge is a crease
  Polylines features;            ///< user feature lines (snapped as well)
  /// Vertices off the feature lines whose angle deficit |2 pi - sum of angles| is at least this
  /// (radians) are apexes, kept as output vertices at their input coordinates (0: none).
  double apex_deficit_rad = 0.5;
  /// The detected feature lines are thinned (Douglas-Peucker, ends and corners kept) to within
  /// this many l_rec: their kept vertices stay input vertices exactly (0: every vertex kept).
  double feature_tolerance = 0.05;
  int relax_iterations = 4;
  /// Measure the sampled distances both ways (hausdorff*, mean_distance, far_samples_*): about a
  /// fifth of the time at 1M faces. False leaves them 0; validity and quality are always reported.
  bool report_distances = true;
  RunControl control;
};

struct ReconstructReport {
  std::size_t input_vertices = 0, input_faces = 0, output_vertices = 0, output_faces = 0;
  double voxel = 0;
  std::size_t active_voxels = 0, inside_voxels = 0;
  std::size_t winding_evaluations = 0;  ///< voxels whose sign took a winding number (the rest share a region's)
  std::size_t sign_tests = 0;           ///< voxels whose sign was tested, by either method
  std::string sign_method;
  /// Faces of a closed manifold input written in the other order, reversed before the rest (0: none).
  std::size_t input_faces_reoriented = 0;
  std::size_t feature_edges = 0, feature_lines = 0, feature_corners = 0;
  std::size_t features_snapped = 0, features_left = 0;
  /// Why every feature was left, where the snap failed outright (empty otherwise).
  std::string features_error;
  std::size_t feature_points_dropped = 0;  ///< detected line vertices within feature_tolerance of the thinned lines
  std::size_t apexes = 0, apexes_snapped = 0;  ///< 0-dimensional features found, and kept as vertices
  std::size_t edges_flipped = 0;
  /// Repairs of triangles under 20 degrees: flips, edge collapses, free vertices moved in their fan's plane.
  std::size_t needle_flips = 0, needle_collapses = 0, needle_moves = 0;
  std::size_t vertices_restored = 0;  ///< relaxed vertices put back where the level set had them (undoing crossings)
  double hausdorff = 0;              ///< two-sided, sampled (vertices and face centroids)
  double hausdorff_input_to_output = 0, hausdorff_output_to_input = 0;
  double hausdorff_away_from_features = 0;  ///< samples farther than 2 l_rec from feature lines
  double mean_distance = 0;
  /// Samples (vertices and face centroids) of each side farther than l_rec / 2 from the other
  /// side (issue 24's bound), of samples_input and samples_output: where and how much of the
  /// surface a Hausdorff figure above the bound comes from.
  std::size_t far_samples_input_to_output = 0, far_samples_output_to_input = 0;
  std::size_t samples_input = 0, samples_output = 0;
  double volume_before = 0, volume_after = 0;
  double min_angle_deg = 0;
  double edge_min = 0, edge_mean = 0, edge_max = 0, edge_stddev = 0;
  /// Faces by their smallest angle: counts in [0,1), [1,5), [5,10), [10,15), [15,20), [20,30),
  /// [30,40), [40,50), [50,60] degrees (kAngleBins holds the lower bounds).
  static constexpr std::array<double, 9> kAngleBins{0, 1, 5, 10, 15, 20, 30, 40, 50};
  std::array<std::size_t, 9> angle_histogram{};
  double share_min_angle_20 = 0;       ///< share of the faces with every angle >= 20 degrees
  std::size_t faces_under_5 = 0;       ///< faces with an angle under 5 degrees
  std::size_t faces_under_5_at_fixed = 0;  ///< of those, faces whose smallest angle is at a kept corner (other than two chain edges meet there)
  /// Of those, faces with all three vertices on kept feature lines (lines of the input closer
  /// together than the face: no repair can widen them without moving a feature).
  std::size_t faces_under_5_on_features = 0;
  /// Faces whose smallest angle is under 1e-3 degrees (or exactly collinear): counted as defects.
  std::size_t degenerate_faces = 0;
  /// Edges with neither end on a feature: their length range and the share within [0.5, 1.6] l_rec.
  double edge_free_min = 0, edge_free_max = 0, share_edges_in_range = 0;
  bool closed = false, manifold = false;
  std::size_t self_intersecting_pairs = 0;
  /// Closed, manifold, no self-intersecting pair and no degenerate face.
  bool valid = false;
  std::string defects;  ///< what is left when not valid (empty when valid)
  Timings timings_s;
};

struct ReconstructResult {
  Mesh mesh;
  ReconstructReport report;
};

ReconstructResult reconstruct(const Mesh& mesh, const ReconstructParams& params);

}  // namespace lode
