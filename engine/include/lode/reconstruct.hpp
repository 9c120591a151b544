// `lode reconstruct`: rebuilds an orebody wireframe into a uniform, good mesh with facets of
// side about l_rec while keeping its features (Li et al. 2021 section 2.2): a signed distance
// band on an OpenVDB grid (exact distances from the triangles, kernels/field/band_distance; the
// sign from the pseudo-normal at each voxel's closest face for a valid closed input, else from
// generalized winding numbers, so holes, non-manifold edges and self-intersections of real
// wireframes do not break it), iso-surface extraction, snapping to the input's feature lines and corners (creases stay
// sharp), then tangential relaxation and valence-improving flips with every vertex projected
// back onto the input surface.
#pragma once

#include <cstddef>
#include <string>

#include "lode/control.hpp"
#include "lode/mesh.hpp"

namespace lode {

struct ReconstructParams {
  double edge = 0;               ///< l_rec, model units (> 0)
  double feature_angle_deg = 40; ///< dihedral angle above which an input edge is a crease
  Polylines features;            ///< user feature lines (snapped as well)
  int relax_iterations = 4;
  RunControl control;
};

struct ReconstructReport {
  std::size_t input_vertices = 0, input_faces = 0, output_vertices = 0, output_faces = 0;
  double voxel = 0;
  std::size_t active_voxels = 0, inside_voxels = 0;
  std::size_t winding_evaluations = 0;  ///< voxels whose sign took a winding number (the rest share a region's)
  std::size_t sign_tests = 0;           ///< voxels whose sign was tested, by either method
  std::string sign_method;
  std::size_t feature_edges = 0, feature_lines = 0, feature_corners = 0;
  std::size_t features_snapped = 0, features_left = 0;
  std::size_t edges_flipped = 0;
  std::size_t vertices_restored = 0;  ///< relaxed vertices put back where the level set had them (undoing crossings)
  double hausdorff = 0;              ///< two-sided, sampled (vertices and face centroids)
  double hausdorff_input_to_output = 0, hausdorff_output_to_input = 0;
  double hausdorff_away_from_features = 0;  ///< samples farther than 2 l_rec from feature lines
  double mean_distance = 0;
  double volume_before = 0, volume_after = 0;
  double min_angle_deg = 0;
  double edge_min = 0, edge_mean = 0, edge_max = 0, edge_stddev = 0;
  bool closed = false, manifold = false;
  std::size_t self_intersecting_pairs = 0;
  Timings timings_s;
};

struct ReconstructResult {
  Mesh mesh;
  ReconstructReport report;
};

ReconstructResult reconstruct(const Mesh& mesh, const ReconstructParams& params);

}  // namespace lode
