// Local remeshing of a region of a mesh: Li et al. 2021's reconstruction step (section 2.4, a
// global remesh there) made local, so that the region an update deforms has well-shaped
// triangles before the Laplacian solve and again after it. The operators are those of Botsch &
// Kobbelt 2004, "A remeshing approach to multiresolution modeling": split edges longer than
// 4/3 of the target length, flip edges where that raises the smaller triangle angle, and move
// free vertices tangentially toward their neighbours' centroid, then back onto the surface as
// it was at the start (closest point), so the shape is kept while the triangles improve.
//
// Restricted to the region: only region vertices move, only edges with both ends in the region
// are split or flipped, locked vertices (deformation points, chain vertices) never move and
// locked edges (the chains) are never split or flipped, so every constraint the embedding laid
// survives, and everything outside the region keeps its bits and its faces. Collapses (when
// asked) remove only vertices the edit itself made, so the input's vertex ids stay stable; other
// short edges with a free end are lengthened by the relaxation instead (in a resident model,
// vertices its earlier edits made may be collapsed too: LocalRemeshParams::made). The target length grows away from the locked vertices (geodesic
// distance along edges), from `target_edge` at them to `max_edge`, so a dense control line on
// a coarse mesh refines a band around it, not the whole region. Every change goes through the
// EditMesh journal. Deterministic: edges and vertices are visited in a fixed order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "kernels/edit/edit_mesh.hpp"

namespace lode::kernels {

struct LocalRemeshParams {
  /// Target length at the locked vertices (model units; <= 0: no splits); at a kept vertex
  /// whose chain edge to another kept vertex is shorter, that edge's length (down to a
  /// `grade_floor` of this), so two control points close together get small triangles, not needles.
  double target_edge = 0;
  double grade_floor = 1.0 / 16;  ///< the graded target never goes below this fraction of target_edge
  double gradation = 0.5;  ///< growth of the target length per unit of distance from them
  double max_edge = std::numeric_limits<double>::infinity();  ///< the target never exceeds this
  int iterations = 3;      ///< rounds of split, flip and relax
  int rings = 2;           ///< rings of vertices around the bad faces worked on with them
  int relax_sweeps = 1;    ///< relaxation sweeps per round
  double relax_lambda = 0.6;
  /// Flips only between faces whose normals differ by less than this (degrees): a flip across a
  /// crease would change the surface.
  double flip_crease_deg = 12;
  /// Vertices with an edge around them sharper than this (degrees between the face normals)
  /// are on a crease or a corner and do not move.
  double feature_angle_deg = 25;
  bool split = true, flip = true, relax = true;
  /// Project relaxed vertices onto the region's surface as it was when the call began.
  bool project = true;
  /// Work only on the faces at the focus: the needles and caps elsewhere are left as they are
  /// (a second pass, after a first that has tried them).
  bool focus_only = false;
  /// Split edges of a free vertex whose fan has faces more than this obtuse (degrees); 180: never.
  double max_angle_deg = 180;
  /// Collapse the short edges of needles (shorter than collapse_ratio times their face's
  /// longest edge) and caps' apexes, removing only vertices with ids >= first_new (made by the
  /// edit, so the input's ids stay stable) that are not in `keep` (control vertices). A chain
  /// vertex collapses along its chain, or into a free neighbour that then takes its place on
  /// the chain; a collapse is made only when it raises the worst angle of the faces it changes
  /// and tilts none of them more than collapse_tilt_deg.
  bool collapse = false;
  uint32_t first_new = std::numeric_limits<uint32_t>::max();
  /// In a resident model, the vertices with ids from here up to first_new were made by its
  /// earlier edits (the model's own vertices come first and are never removed). With
  /// `collapse`, those may be removed as well as this edit's, and their edges shorter than
  /// coarsen_ratio of the target are collapsed where the worst angle stays above 25 degrees or
  /// improves: a part edited again and again keeps the density the target asks for instead of
  /// every edit's vertices. The compaction then moves the last vertices into the freed ids.
  uint32_t first_removable = std::numeric_limits<uint32_t>::max();
  double coarsen_ratio = 0.8;
  double collapse_ratio = 0.6;
  double collapse_tilt_deg = 20;
  /// Slide chain vertices (not in `keep`, on one chain; input vertices the chain passes through
  /// too: they are in the region, so the solve moves them anyway) along
  /// their chain edges to where the worst angle of their fan is largest: the chain stays on its
  /// control segment (a vertex between two chain neighbours on one segment moves on the chain's
  /// own edges), and the short chain edges beside a control point or a crossing lengthen.
  bool slide = false;
};

struct LocalRemeshStats {
  std::size_t splits = 0, flips = 0, moves = 0, rejected_moves = 0, collapses = 0;
  std::size_t apex_snaps = 0;  ///< free vertices moved onto a chain edge next to a cap (see chain_events)
  std::size_t slides = 0;      ///< chain vertices the edit made moved along their chain (see chain_events)
  /// Vertices the collapses left without faces (compact them away with compact_vertices).
  std::vector<uint32_t> removed;
  /// What the collapses, apex snaps and slides did to the chains, in the order made, for the
  /// caller to replay (then drop the removed vertices):
  /// - took_place: the free vertex moved.second took chain vertex moved.first's place (and its
  ///   target);
  /// - inserted: a free vertex moved onto a chain edge (a, b) at parameter t, which was flipped
  ///   away: it joins the chain between a and b, its target t of the way from a's to b's;
  /// - slid: chain vertex v moved t of the way along its chain edge toward its chain neighbour
  ///   a (b unused): its target moves t of the way toward a's.
  /// A removed chain vertex not handed on left its chain (its neighbours along it now share an
  /// edge).
  struct ChainInsert {
    uint32_t v, a, b;
    double t;
  };
  struct ChainEvent {
    enum class Kind : uint8_t { took_place, inserted, slid };
    Kind kind;
    std::pair<uint32_t, uint32_t> moved;
    ChainInsert inserted;
  };
  std::vector<ChainEvent> chain_events;
  std::size_t region_faces = 0;
};

/// Remeshes the faces around `region` (vertex ids; new vertices are appended to it). `locked`
/// lists vertices that must not move, `locked_edges` edges (min id << 32 | max id, sorted) that
/// must be neither split nor flipped (kept sorted and current when collapses change the chains);
/// `keep` lists vertices that are never removed. `focus` lists the vertices where the caller made its
/// triangles (empty: all of the region): around them every triangle outside [20, 135] degrees
/// is worked on, elsewhere only needles and caps (an angle under 5 or over 160 degrees).
LocalRemeshStats remesh_region(EditMesh& m, std::vector<uint32_t>& region, std::span<const uint32_t> locked,
                               std::vector<uint64_t>& locked_edges, std::span<const uint32_t> focus,
                               const LocalRemeshParams& params, std::span<const uint32_t> keep = {});

/// The cosine of the smallest angle of the triangle (a, b, c) (its largest cosine; 1 for a
/// degenerate one): comparing these compares smallest angles without trigonometry.
double triangle_max_cos(const double* a, const double* b, const double* c);

/// The smallest angle (degrees) of the triangle (a, b, c); 0 for a degenerate one.
double triangle_min_angle_deg(const double* a, const double* b, const double* c);

}  // namespace lode::kernels
