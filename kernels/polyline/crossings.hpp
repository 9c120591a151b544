// Crossings of control polylines with each other and with themselves, and the shared nodes that
// make them topologically consistent (Li et al. 2021 section 2.1: "adjust the intersection position
// of control polylines to ensure the accurate intersection of each control polyline, so that the
// updated orebody model could snap all control polylines accurately").
//
// Method. Candidate segment pairs come from a uniform grid hash: each segment is cut into pieces
// no longer than a cell and registered in the cells its pieces' boxes (grown by half the
// tolerance) touch, so a long diagonal segment costs O(length / cell) entries, not a box full of
// cells. The cell size starts at four times the median segment length and doubles while the entry
// count exceeds a fixed multiple of the segment count. Pairs sharing a cell are tested with the
// segment-segment closest points of Ericson, "Real-Time Collision Detection" (2005) section
// 5.1.9, the line parameters taken from cross products (accurate for nearly parallel segments)
// and everything relative to the first segment's first point (a local origin, for precision at
// mine coordinates). Expected O(n log n) (sorts of the grid entries and of the pairs).
//
// From segment pairs to crossings. Two lines crossing near a vertex, or at a tiny angle, are
// within the tolerance along several consecutive segment pairs; such pairs form one contact
// zone (neighbouring pairs whose shared vertex is itself within the tolerance of the other
// segment) and make one crossing, the pair of the zone with the smallest gap. A polyline only
// touches itself between segments that are more than 2 * tolerance of polyline apart, and not
// where the contact runs continuously into its own neighbourhood (a spike narrower than the
// tolerance, dense zig-zag digitising): that is shape, not a crossing. Where two polylines
// overlap along a stretch, the whole stretch is one zone and gives one node.
//
// The node. The crossing's node is the midpoint of the two closest points, or, where a vertex of
// either polyline lies within the tolerance of that midpoint, the nearest such vertex (reused
// rather than adding a near-duplicate). Nodes within the tolerance of each other (three
// polylines meeting, two zones close together) are merged, by single linkage, into one group
// with one position, so a group maps to one mesh vertex.
//
// Determinism: every stage writes per-item results that are sorted or compacted in index order;
// the output is the same bits with any thread count. Segments with a non-finite coordinate are
// skipped (the engine rejects such input; here it must merely not crash).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "kernels/core/mesh_view.hpp"
#include "kernels/polyline/control_polylines.hpp"

namespace lode::kernels {

/// Thrown by find_crossings when the segments are so tangled (hundreds of thousands of points
/// within the tolerance of each other) that the candidate pairs would exceed a budget of
/// 128 per segment plus 16 million: the search would be quadratic in time and memory.
struct TooManyCrossings : std::runtime_error {
  std::size_t segments = 0, candidate_pairs = 0;
  TooManyCrossings(std::size_t segs, std::size_t pairs)
      : std::runtime_error("too many crossing candidates"), segments(segs), candidate_pairs(pairs) {}
};

struct Crossing {
  uint32_t a = 0, b = 0;          ///< polylines, a <= b (a == b: the polyline touches itself)
  uint32_t seg_a = 0, seg_b = 0;  ///< segment k of a polyline joins its points k and k + 1 (the last segment of a
                                  ///< closed one joins its last point to point 0); seg_a < seg_b when a == b.
                                  ///< Indices into the polylines given to find_crossings.
  double t_a = 0, t_b = 0;        ///< closest points: segment start + t * (end - start)
  double gap = 0;                 ///< closest distance between the two segments (<= tolerance)
  double x = 0, y = 0, z = 0;     ///< the shared node, world coordinates; bit-identical within a group
  uint32_t group = 0;             ///< crossings whose nodes were merged share a group (and x, y, z)
  uint8_t reuses_vertex = 0;      ///< 1: x, y, z is an existing vertex (of a polyline of the group); 0: the
                                  ///< midpoint of the closest points of one of the group's crossings
  uint32_t node = kNoNode;        ///< node id in the output polylines (ControlPolylines::node), set by
                                  ///< insert_crossing_nodes and later stages
  uint32_t source_a = kNoNode, source_b = kNoNode;  ///< input polylines of a and b (set by preprocess_polylines)
};

/// All crossings and touches of the polylines within `tolerance` (3D closest distance between two
/// segments <= tolerance), one per contact zone, sorted by (a, b, seg_a, seg_b), groups numbered
/// in that order. tolerance = 0 finds only exact contacts (shared points, exactly intersecting
/// segments), which floating-point 3D data rarely has: pass a small positive tolerance (the
/// update pipeline passes a small fraction of the mesh's mean edge length).
/// Preconditions (assert): `in` well formed, tolerance >= 0 and finite.
std::vector<Crossing> find_crossings(const PolylinesView& in, double tolerance);

struct InsertResult {
  ControlPolylines lines;
  std::size_t points_inserted = 0;  ///< new points placed at a node
  std::size_t points_snapped = 0;   ///< existing vertices reused as a node (moved onto it by at most ~tolerance
                                    ///< when the node belongs to the other polyline)
};

/// Makes every crossing a shared node of its polylines: in each of a and b, the nearest vertex
/// within `tolerance` of the node (that is not already another group's node) is moved onto it,
/// otherwise a new point with the node's coordinates is inserted in the crossing's segment, ordered
/// by t. Nodes are flagged kKeyCrossing; one group gets one node id. Sets crossings[i].node.
/// Polyline indices and order do not change, so crossings keep referring to the right polylines.
/// `crossings` must come from find_crossings(in.view(), tolerance) with the same tolerance.
InsertResult insert_crossing_nodes(const ControlPolylines& in, std::span<Crossing> crossings, double tolerance);

/// Sets crossings[i].node to the node id of the crossing point with the crossing's coordinates
/// in `p` (kNoNode if there is none). For use after later stages renumber the nodes.
void assign_crossing_nodes(const ControlPolylines& p, std::span<Crossing> crossings);

}  // namespace lode::kernels
