// `lode check`: the wireframe verify of mining packages. Counts and locates every defect that
// stops a wireframe from being a valid solid (open edges, non-manifold edges and vertices,
// inconsistent orientation, degenerate and duplicate faces, duplicate vertices,
// self-intersections) and measures it (volume, area, bounding box).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "lode/control.hpp"
#include "lode/mesh.hpp"

namespace lode {

struct CheckParams {
  bool self_intersections = true;  ///< the pair search is the costliest stage; off skips it
  std::size_t max_listed = 100;    ///< how many offending elements each list keeps
  RunControl control;
};

struct CheckReport {
  std::size_t vertices = 0, faces = 0, unreferenced_vertices = 0;
  std::size_t border_edges = 0;          ///< edges with one face
  std::size_t non_manifold_edges = 0;    ///< edges with three or more faces
  std::size_t non_manifold_vertices = 0; ///< vertices whose faces form more than one fan
  std::size_t flipped_edges = 0;         ///< edges whose two faces disagree in orientation
  std::size_t degenerate_faces = 0;      ///< repeated vertex ids or collinear corners
  std::size_t duplicate_faces = 0;       ///< faces on the same three vertices as an earlier face
  std::size_t duplicate_vertices = 0;    ///< vertices at exactly the position of an earlier one
  std::size_t self_intersecting_pairs = 0;
  bool self_intersections_checked = false;
  std::size_t components = 0, boundary_loops = 0;
  bool closed = false;      ///< no border edges
  bool manifold = false;    ///< no non-manifold edges or vertices
  bool oriented = false;    ///< no flipped edges: the faces' order agrees across every edge
  bool orientable = false;  ///< the faces can be made to agree (no Moebius-like conflict)
  bool outward = false;     ///< closed, oriented and with positive signed volume
  std::size_t faces_to_flip = 0;  ///< faces a consistent outward orientation reverses
  /// Closed, manifold, orientable and free of degenerate faces, duplicate faces and
  /// self-intersections: the wireframe bounds a well-defined solid. Mixed face order alone
  /// (oriented == false) does not make it invalid: it is reported, `volume` is measured as if
  /// the faces were unified, and `lode repair` unifies them.
  bool valid = false;
  double signed_volume = 0;  ///< with the faces as given
  double volume = 0;         ///< enclosed volume with the faces unified and turned outward
  double area = 0;
  std::array<double, 3> bbox_min{0, 0, 0}, bbox_max{0, 0, 0};

  // Where the defects are (up to max_listed each): vertex-id pairs for edges, face ids, vertex ids.
  std::vector<std::pair<uint32_t, uint32_t>> border_edge_list, non_manifold_edge_list, flipped_edge_list;
  std::vector<uint32_t> non_manifold_vertex_list, degenerate_face_list, duplicate_face_list, duplicate_vertex_list;
  std::vector<std::pair<uint32_t, uint32_t>> self_intersecting_pair_list;

  Timings timings_s;
};

/// Checks a mesh. Never throws for defects (they are what it reports); throws InvalidInput only
/// for a structurally unusable mesh (face ids out of range, coordinates not finite).
CheckReport check(const Mesh& mesh, const CheckParams& params = {});

/// Throws InvalidInput naming the first face or vertex at fault when ids are out of range,
/// the face array is not a multiple of 3, or a coordinate is NaN or infinite or larger in
/// magnitude than 1e15 (where the computation would overflow).
void validate_mesh(const Mesh& mesh, const std::string& what = "mesh");

}  // namespace lode
