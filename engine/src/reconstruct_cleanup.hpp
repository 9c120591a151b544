// Needle and cap removal for `lode reconstruct` (internal to the engine). The level set's
// triangles are fine once relaxed, but snapping the input's feature lines into them leaves
// needles (a short edge) and caps (an angle near 180 degrees) at and beside the chains, which
// relaxation cannot fix because chain vertices do not move. Each bad triangle is repaired by
// the best of: flipping one of its edges (never a chain edge) or collapsing one of its edges
// (the half-edge collapse of Hoppe et al. 1993, kernels/edit collapse_edge), chosen by the
// smallest angle it leaves around it (a local max-min criterion, as Delaunay flips use), taken
// only when that angle grows and no face turns more than a bound. Features stay exact: a chain
// vertex only collapses along its chain and only where the merged chain edge still lies on the
// feature segments; fixed vertices (corners, apexes, borders) never move or vanish.
#pragma once

#include <cstdint>
#include <vector>

#include "kernels/edit/edit_mesh.hpp"
#include "kernels/geometry/segment_grid.hpp"

namespace lode::rec {

enum VertexKind : uint8_t { kFree = 0, kChain = 1, kFixed = 2 };

struct CleanupParams {
  double l_rec = 1;
  double goal_deg = 20;       ///< triangles whose smallest angle is under this are worked on
  double max_turn_deg = 20;   ///< no face may turn further than this (keeps the surface where it was)
  double max_edge = 1.6;      ///< no collapse makes an edge longer than this many l_rec
  double on_line = 0;         ///< distance within which a point lies on a feature segment
  /// A chain vertex this close to another line vertex may merge into it even where the merged
  /// chain edges then leave the lines by up to this much (0: never; vertices in fixed_extra never).
  double tiny_chain = 0;
  int rounds = 6;
};

struct CleanupStats {
  std::size_t flips = 0, collapses = 0, moves = 0;
  std::size_t refused_crossing = 0;  ///< repairs left out because a face they make would cross another
};

/// Vertex kinds: kFixed for corners of the chain graph (other than two chain edges), border
/// and non-manifold vertices and those flagged in `fixed_extra`; kChain for the other vertices
/// on a chain edge (both ends on the segments and its midpoint too); kFree otherwise.
std::vector<uint8_t> vertex_kinds(const kernels::EditMesh& m, const kernels::SegmentGrid& segments, double on_line,
                                  const std::vector<uint8_t>& fixed_extra);

/// Works the bad triangles (sorted by their smallest angle, then vertex ids: the same result
/// whatever the thread count) in rounds until a round changes nothing. Collapsed vertices are
/// left without faces and flagged in `dead` (the caller compacts); vertices moved (free ones,
/// in the plane of their fan) are flagged in `moved`. `kind` is recomputed each round with
/// `fixed_extra` (vertices that never move: apexes).
CleanupStats remove_needles(kernels::EditMesh& m, std::vector<uint8_t>& kind, std::vector<uint8_t>& dead,
                            std::vector<uint8_t>& moved, const kernels::SegmentGrid& segments,
                            const std::vector<uint8_t>& fixed_extra, const CleanupParams& p);

}  // namespace lode::rec
